// evade eval --controller KIND[:ARG] --dataset 1d|2d|3d|combined [--seeds 10] [--episodes 100]
//            [--seed-base 1000000000] [--threads 2] [--json out.json] [--record dir]
// Runs the benchmark's evaluation protocol and prints the Table II block.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "controllers/apf_supervised_controller.hpp"
#include "eval/evaluator.hpp"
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
};

nlohmann::json report_json(const EvalReport& r, const std::string& controller) {
  auto ms = [](const MeanStd& m) { return nlohmann::json{{"mean", m.mean}, {"std", m.std}}; };
  nlohmann::json j;
  j["controller"] = controller;
  j["dataset"] = dataset_name(r.options.dataset);
  j["benchmark_version"] = spec::kBenchmarkVersion;
  j["seed_base"] = r.options.seed_base;
  j["episodes_per_seed"] = r.options.episodes;
  j["summary"] = {{"success", ms(r.success)},
                  {"collision", ms(r.collision)},
                  {"failure", ms(r.failure)},
                  {"episode_length", ms(r.episode_length)}};
  j["seeds"] = nlohmann::json::array();
  for (const SeedRates& s : r.seeds)
    j["seeds"].push_back({{"seed", s.seed},
                          {"success", s.success},
                          {"collision", s.collision},
                          {"failure", s.failure},
                          {"episode_length", s.episode_length}});
  j["episodes"] = nlohmann::json::array();
  for (const EpisodeResult& e : r.episodes)
    j["episodes"].push_back({{"seed", e.seed},
                             {"index", e.index},
                             {"outcome", outcome_name(e.outcome)},
                             {"type", motion_type_name(e.type)},
                             {"steps", e.steps},
                             {"min_clearance", e.min_clearance},
                             {"return", e.episode_return}});
  j["wall_time_s"] = r.wall_time_s;
  j["steps_per_s_time"] = r.env_steps_per_s;
  j["threads"] = r.options.threads;
  return j;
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
}

}  // namespace

void register_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Run the benchmark evaluation protocol for a controller");
  static EvalArgs a;
  cmd->add_option(
         "--controller", a.controller,
         "KIND[:ARG]: scripted, zero, apf[:PARAMS.json], policy:MODEL, "
         "policy+apf:MODEL,PARAMS[,clearance=M][,hold=N], supervised:KIND[:ARG],PARAMS[,...]")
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
  cmd->callback([] {
    EvalOptions o;
    if (!parse_dataset(a.dataset, &o.dataset))
      throw CliError("--dataset: unknown dataset '" + a.dataset +
                     "' (known: 1d, 2d, 3d, combined)");
    if (a.seeds < 1) throw CliError("--seeds: must be >= 1, got " + std::to_string(a.seeds));
    if (a.episodes < 1)
      throw CliError("--episodes: must be >= 1, got " + std::to_string(a.episodes));
    if (a.threads < 1) throw CliError("--threads: must be >= 1, got " + std::to_string(a.threads));
    ControllerFactory factory;
    std::shared_ptr<SupervisorUsage> usage;
    try {
      SupervisedSpec supervised;  // policy+apf / supervised: count the sources it used
      if (parse_supervised_spec(a.controller, &supervised)) {
        usage = std::make_shared<SupervisorUsage>();
        factory = make_supervised_factory(supervised, usage);
      } else {
        factory = make_controller_factory(a.controller);
      }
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
    const EvalReport report = evaluate(factory, o, SimModel::load());
    std::printf("%s", format_table(report, a.controller).c_str());
    if (usage) std::printf("%s", usage->format().c_str());
    std::printf("  (%.1f s wall, %.0f env steps/s on %d thread%s)\n", report.wall_time_s,
                report.env_steps_per_s, o.threads, o.threads == 1 ? "" : "s");
    if (!a.json_path.empty()) {
      nlohmann::json j = report_json(report, a.controller);
      if (usage) j["supervisor"] = usage->to_json();
      write_file_atomic(a.json_path, j.dump(1) + "\n");
    }
    if (!a.record_dir.empty()) write_records(report, a.record_dir);
  });
}

}  // namespace evade::cli
