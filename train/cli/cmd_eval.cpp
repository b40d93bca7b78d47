// evade eval --controller KIND[:ARG] --dataset 1d|2d|3d|combined [--seeds 10] [--episodes 100]
//            [--seed-base 1000000000] [--threads 2] [--json out.json] [--record dir]
//            [--faults KIND[:RATE[:CYCLES]],...] [--perception PROFILE|k=v,...]
// Runs the benchmark's evaluation protocol and prints the Table II block.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "eval/eval_json.hpp"
#include "output_file.hpp"

namespace evade::cli {

namespace {

struct EvalArgs {
  std::string controller;
  std::string dataset;
  int seeds = spec::kEvalSeeds;
  int episodes = spec::kEvalEpisodes;
  unsigned long long seed_base = spec::kEvalSeedBase;
  int threads = 2;
  std::string json_path;
  std::string record_dir;
  bool no_obstacle = false;
  bool no_noise = false;
  std::string faults;
  std::string perception = "ideal";
};

std::string format_faults(const EvalReport& r) {
  std::string s = "  Faults active:";
  for (const FaultSpec& f : r.options.faults) {
    char buf[160];
    const long long n = r.fault_cycles[static_cast<int>(f.kind)];
    std::snprintf(buf, sizeof buf, " %s %.1f %% of cycles (%.2g bursts/s x %d cycles);",
                  fault_kind_name(f.kind), r.total_cycles > 0 ? 100.0 * n / r.total_cycles : 0.0,
                  f.rate, f.cycles);
    s += buf;
  }
  return s + "\n";
}

void write_records(const EvalReport& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const EpisodeResult& e : r.episodes) {
    std::string csv =
        "step,t,ee_x,ee_y,ee_z,obstacle_x,obstacle_y,obstacle_z,target_x,target_y,target_z,"
        "clearance\n";
    char line[512];
    for (const StepRecord& s : e.trajectory) {
      std::snprintf(
          line, sizeof line, "%d,%.2f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s.step,
          s.step * spec::kControlDt, s.ee[0], s.ee[1], s.ee[2], s.obstacle[0], s.obstacle[1],
          s.obstacle[2], s.target[0], s.target[1], s.target[2], s.clearance);
      csv += line;
    }
    char name[256];
    std::snprintf(name, sizeof name, "/seed%llu_ep%03d_%s_%s.csv",
                  static_cast<unsigned long long>(e.seed), e.index, motion_type_name(e.type),
                  outcome_name(e.outcome));
    write_file_atomic(dir + name, csv);
  }
  // Every collision's contact report, one row each (benchmark v2, item 3).
  std::string contacts =
      "seed,index,type,outcome,kind,geometry,other_geometry,time,step,substep,depth,point_x,"
      "point_y,point_z,robot_speed,relative_speed,moving\n";
  for (const EpisodeResult& e : r.episodes) {
    if (!e.has_contact) continue;
    const ContactReport& c = e.contact;
    char line[512];
    std::snprintf(
        line, sizeof line, "%llu,%d,%s,%s,%s,%s,%s,%.3f,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%s\n",
        static_cast<unsigned long long>(e.seed), e.index, motion_type_name(e.type),
        outcome_name(e.outcome), contact_kind_name(c.kind), ur5e::kCapsules[c.capsule].name,
        c.other_capsule >= 0 ? ur5e::kCapsules[c.other_capsule].name : "", c.time, c.step,
        c.substep, c.depth, c.point[0], c.point[1], c.point[2], c.robot_speed, c.relative_speed,
        c.moving ? "moving" : "standstill");
    contacts += line;
  }
  write_file_atomic(dir + "/contacts.csv", contacts);
}

}  // namespace

void register_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Run the benchmark evaluation protocol for a controller");
  static EvalArgs a;
  cmd->add_option(
         "--controller", a.controller,
         "KIND[:ARG]: scripted, zero, apf[:PARAMS.json], policy:MODEL, "
         "policy+apf:MODEL,PARAMS[,clearance=M][,hold=N], supervised:KIND[:ARG],PARAMS[,...], "
         "policy+filter:MODEL[,FILTER.json], filter:KIND[:ARG][,FILTER.json], "
         "firmware:MODEL,PARAMS[,...], oracle[:MODEL][,horizon=N,...] (privileged yardstick)")
      ->required();
  cmd->add_option("--dataset", a.dataset, "1d | 2d | 3d | combined")->required();
  cmd->add_option("--seeds", a.seeds, "Number of evaluation seeds (default 10)");
  cmd->add_option("--episodes", a.episodes, "Episodes per seed (default 100)");
  cmd->add_option("--seed-base", a.seed_base, "First evaluation seed (default 1000000000)");
  cmd->add_option("--threads", a.threads, "Worker threads (default 2)");
  cmd->add_option("--json", a.json_path, "Write the full report as JSON");
  cmd->add_option("--record", a.record_dir,
                  "Write per-episode trajectories as CSV into this directory");
  cmd->add_flag("--no-obstacle", a.no_obstacle, "Park the obstacle far away (reachability check)");
  cmd->add_flag("--no-noise", a.no_noise, "Disable observation and action noise");
  cmd->add_option("--faults", a.faults,
                  "Inject faults, KIND[:RATE[:CYCLES]][,...]: policy-nan, policy-range, "
                  "obstacle-stale, obstacle-frozen, joints-stale, joints-frozen; RATE bursts/s "
                  "(default 1), CYCLES per burst (default 20 = 0.2 s)");
  cmd->add_option("--perception", a.perception,
                  "How the obstacle is measured (benchmark v2, item 4): ideal (default), camera, "
                  "degraded, or rate=HZ,latency=S,noise=M,dropout=P (a profile then keys to "
                  "override; a value LO..HI is drawn per episode)");
  cmd->callback([] {
    EvalOptions o;
    if (!parse_dataset(a.dataset, &o.dataset))
      throw CliError("--dataset: unknown dataset '" + a.dataset +
                     "' (known: 1d, 2d, 3d, combined)");
    if (a.seeds < 1) throw CliError("--seeds: must be >= 1, got " + std::to_string(a.seeds));
    if (a.episodes < 1)
      throw CliError("--episodes: must be >= 1, got " + std::to_string(a.episodes));
    if (a.threads < 1) throw CliError("--threads: must be >= 1, got " + std::to_string(a.threads));
    try {
      o.env.perception = parse_perception(a.perception);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--perception: ") + e.what());
    }
    if (!a.faults.empty()) {  // before the controller: a bad --faults is named first
      try {
        o.faults = parse_faults(a.faults);
      } catch (const std::invalid_argument& e) {
        throw CliError(std::string("--faults: ") + e.what());
      }
      try {
        check_faults_supported(a.controller, o.faults);
      } catch (const std::invalid_argument& e) {
        throw CliError(std::string("--faults: ") + e.what());
      }
    }
    EvalController controller;
    try {
      controller = make_eval_controller(a.controller, o.env.perception);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--controller: ") + e.what());
    }
    o.seeds = a.seeds;
    o.episodes = a.episodes;
    o.seed_base = a.seed_base;
    o.threads = a.threads;
    o.env.obstacle = !a.no_obstacle;
    o.env.observation_noise = o.env.action_noise = !a.no_noise;
    o.env.record = !a.record_dir.empty();
    const EvalReport report = evaluate(controller.factory, o, SimModel::load());
    std::printf("%s", format_table(report, a.controller).c_str());
    if (controller.supervisor_usage)
      std::printf("%s", controller.supervisor_usage->format().c_str());
    if (controller.filter_usage) std::printf("%s", controller.filter_usage->format().c_str());
    if (!o.faults.empty()) std::printf("%s", format_faults(report).c_str());
    std::printf("  (%.1f s wall, %.0f env steps/s on %d thread%s)\n", report.wall_time_s,
                report.env_steps_per_s, o.threads, o.threads == 1 ? "" : "s");
    if (!a.json_path.empty()) {
      const nlohmann::json j = eval_report_json(report, a.controller, controller);
      write_file_atomic(a.json_path, j.dump(1) + "\n");
    }
    if (!a.record_dir.empty()) write_records(report, a.record_dir);
  });
}

}  // namespace evade::cli
