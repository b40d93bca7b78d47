// evade-ursim --dataset D --seed S --episodes N [--perception PROFILE] [--lockstep]
//             [--rtde-port 30004] [--script-port 30002] [--listen 127.0.0.1]
//             [--perception-to HOST:PORT] [--json OUT.json] [--max-wall S]
// The benchmark's MuJoCo UR5e behind RTDE, the secondary interface and a perception sender
// (sim_controller.hpp). Prints "evade-ursim: rtde PORT script PORT" on stdout once listening
// (ports 0: the system picks), then runs N episodes of seed S and writes their outcomes in the
// `evade eval --json` layout.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/output_file.hpp"
#include "eval/eval_json.hpp"
#include "ursim/sim_controller.hpp"

namespace {

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "evade-ursim: error: %s\n", what.c_str());
  std::exit(2);
}

// The `evade eval --json` layout (eval/eval_json.hpp): one seed, the episodes run, and the
// simulated controller's own record under "ursim".
nlohmann::json outcome_json(const evade::ursim::SimController& sim,
                            const evade::ursim::SimOptions& o, const std::string& controller) {
  using namespace evade;
  EvalReport report;
  report.options.dataset = o.dataset;
  report.options.seed_base = o.seed;
  report.options.seeds = 1;
  report.options.episodes = static_cast<int>(sim.results().size());
  report.options.threads = 1;
  report.options.env.perception = o.perception;
  report.episodes = sim.results();
  report.wall_time_s = sim.wall_time_s();
  if (!report.episodes.empty()) summarise_episodes(&report);
  nlohmann::json j = eval_report_json(report, controller, EvalController{});
  j["episodes_per_seed"] = o.episodes;
  j["episodes_completed"] = report.episodes.size();
  nlohmann::json stops = nlohmann::json::array();
  for (const evade::ursim::ProgramStop& s : sim.stops())
    stops.push_back({{"reason", s.reason},
                     {"wall_since_input_s", s.wall_since_input},
                     {"sim_to_standstill_s", s.sim_to_standstill},
                     {"episode", s.episode}});
  j["ursim"] = {{"lockstep", o.lockstep},
                {"program_stops", stops},
                {"refused_programs", sim.refused_programs()},
                {"ticks", sim.timing().ticks},
                {"late_ticks_over_1ms", sim.timing().late_ticks},
                {"max_tick_lateness_s", sim.timing().max_late_s},
                {"max_serve_s", sim.timing().max_serve_s},
                {"max_start_episode_s", sim.timing().max_start_episode_s},
                {"max_step_s", sim.timing().max_step_s},
                {"max_publish_s", sim.timing().max_publish_s}};
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evade-ursim: the benchmark's MuJoCo UR5e behind RTDE (a simulated UR controller)"};
  evade::ursim::SimOptions o;
  std::string dataset = "combined", perception = "ideal", perception_to = "127.0.0.1:30010",
              json_path, controller = "evade-ur";
  unsigned long long seed = o.seed;
  int rtde_port = 30004, script_port = 30002;
  app.add_option("--dataset", dataset, "1d | 2d | 3d | combined (default combined)");
  app.add_option("--seed", seed, "Evaluation seed: episode k is evade eval's episode k of it");
  app.add_option("--episodes", o.episodes, "Episodes to run (default 1)");
  app.add_option("--perception", perception,
                 "Perception profile of benchmark v2: ideal | camera | degraded | k=v,... "
                 "(default ideal; as evade eval --perception)");
  app.add_flag("--lockstep", o.lockstep, "Advance one control step per command (reproducible)");
  app.add_option("--rtde-port", rtde_port, "RTDE port (default 30004; 0: any free port)");
  app.add_option("--script-port", script_port, "Secondary interface port (default 30002; 0: any)");
  app.add_option("--listen", o.listen, "Address to listen on (default 127.0.0.1)");
  app.add_option("--perception-to", perception_to,
                 "HOST:PORT the perception packets go to (default 127.0.0.1:30010)");
  app.add_option("--json", json_path, "Write the episodes' outcomes (evade eval --json layout)");
  app.add_option("--controller-label", controller, "The \"controller\" field of the JSON");
  app.add_option("--max-wall", o.max_wall_s, "Stop after this many seconds of wall time");
  app.add_option("--protective-stop-after", o.protective_stop_after_s,
                 "Simulate a protective stop this long after the program starts [s] (tests)");
  app.add_flag("--exit-on-disconnect", o.exit_on_disconnect,
               "End when the last RTDE client has disconnected (tests)");
  app.add_flag("--quiet", o.quiet, "Only errors on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!evade::parse_dataset(dataset, &o.dataset))
    usage_error("--dataset: unknown dataset '" + dataset + "' (known: 1d, 2d, 3d, combined)");
  if (o.episodes < 1) usage_error("--episodes: must be >= 1, got " + std::to_string(o.episodes));
  try {
    o.perception = evade::parse_perception(perception);
  } catch (const std::invalid_argument& e) {
    usage_error(std::string("--perception: ") + e.what());
  }
  if (rtde_port < 0 || rtde_port > 65535) usage_error("--rtde-port: must be 0..65535");
  if (script_port < 0 || script_port > 65535) usage_error("--script-port: must be 0..65535");
  const size_t colon = perception_to.rfind(':');
  char* end = nullptr;
  const long pport =
      colon == std::string::npos ? -1 : std::strtol(perception_to.c_str() + colon + 1, &end, 10);
  if (colon == std::string::npos || *end != '\0' || pport < 1 || pport > 65535)
    usage_error("--perception-to: '" + perception_to + "' is not HOST:PORT");
  o.seed = seed;
  o.rtde_port = static_cast<uint16_t>(rtde_port);
  o.script_port = static_cast<uint16_t>(script_port);
  o.perception_host = perception_to.substr(0, colon);
  o.perception_port = static_cast<uint16_t>(pport);
  try {
    evade::ursim::SimController sim(o, evade::SimModel::load());
    std::printf("evade-ursim: rtde %u script %u\n", sim.rtde_port(), sim.script_port());
    std::fflush(stdout);
    sim.run();
    if (!json_path.empty())
      evade::cli::write_file_atomic(json_path, outcome_json(sim, o, controller).dump(1) + "\n");
    std::fprintf(stderr, "evade-ursim: %zu of %d episodes in %.1f s\n", sim.results().size(),
                 o.episodes, sim.wall_time_s());
    return sim.results().size() == static_cast<size_t>(o.episodes) ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evade-ursim: error: %s\n", e.what());
    return 2;
  }
}
