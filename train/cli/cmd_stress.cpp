// evade stress --controller KIND[:ARG] [--dataset combined] [--full] [--json FILE]
//              [--plot FILE.png] [--threads 2] [--seed-base N] [--seeds N] [--episodes N]
// The controller under perception slower and older than the benchmark's and beyond the training
// ranges (issue 15, item 3): a grid of latency {0, 20, 40, 80, 120 ms} x rate {100, 30, 15 Hz}
// x dropout {0, 10 %} (noise ideal's 0.005 m, so the grid varies timing only), then the stress
// ranges (benchmark v2, item 5: obstacle speeds x 1.25, radius up to 0.10 m) under ideal, camera
// and degraded. Each cell runs the evaluation protocol, short (2 seeds x 100) by default.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eval/eval_json.hpp"
#include "output_file.hpp"

namespace evade::cli {

namespace {

constexpr double kLatencies[] = {0.0, 0.020, 0.040, 0.080, 0.120};  // [s]
constexpr double kRates[] = {100.0, 30.0, 15.0};                    // [Hz]
constexpr double kDropouts[] = {0.0, 0.10};
const char* const kStressProfiles[] = {"ideal", "camera", "degraded"};

struct StressCell {
  std::string perception;  // spec string
  bool stress_ranges;
  EvalReport report;
};

struct StressArgs {
  std::string controller;
  std::string dataset = "combined";
  bool full = false;
  std::string json_path;
  std::string plot_path;
  int threads = 2;
  unsigned long long seed_base = spec::kEvalSeedBase;
  int seeds = 0;  // 0: the protocol's (2, or 10 with --full)
  int episodes = spec::kEvalEpisodes;
};

std::vector<StressCell> grid() {
  std::vector<StressCell> cells;
  for (double dropout : kDropouts)
    for (double rate : kRates)
      for (double latency : kLatencies) {
        char spec[96];
        std::snprintf(spec, sizeof spec, "rate=%g,latency=%g,dropout=%g", rate, latency, dropout);
        cells.push_back({spec, false, {}});
      }
  for (const char* profile : kStressProfiles) cells.push_back({profile, true, {}});
  return cells;
}

nlohmann::json stress_json(const StressArgs& a, const EvalOptions& o,
                           const std::vector<StressCell>& cells, double wall_s) {
  nlohmann::json j;
  j["controller"] = a.controller;
  j["dataset"] = dataset_name(o.dataset);
  j["benchmark_version"] = spec::kBenchmarkVersion;
  j["seed_base"] = o.seed_base;
  j["seeds"] = o.seeds;
  j["episodes_per_seed"] = o.episodes;
  j["cells"] = nlohmann::json::array();
  for (const StressCell& c : cells) {
    nlohmann::json cell = summary_json(c.report);  // as evade eval's "summary"
    cell["nonfinite_commands"] = c.report.nonfinite_commands;
    cell["perception"] = perception_json(c.report.options.env.perception);
    cell["ranges"] = c.stress_ranges ? "stress" : "benchmark";
    if (c.stress_ranges)
      cell["stress_ranges"] = {{"speed_scale", c.report.options.ranges.speed_scale},
                               {"radius_max", c.report.options.ranges.radius_max}};
    j["cells"].push_back(cell);
  }
  j["wall_time_s"] = wall_s;
  j["threads"] = o.threads;
  return j;
}

std::string table(const std::vector<StressCell>& cells) {
  std::string s =
      "  ranges     perception                            success %  collision % (moving)  "
      "failure %\n";
  char line[256];
  for (const StressCell& c : cells) {
    const EvalReport& r = c.report;
    std::snprintf(line, sizeof line, "  %-9s  %-36s  %6.1f     %6.1f (%5.1f)        %5.1f%s\n",
                  c.stress_ranges ? "stress" : "benchmark", c.perception.c_str(), r.success.mean,
                  r.collision.mean, r.collision_moving.mean, r.failure.mean,
                  r.nonfinite_commands > 0 ? "  NON-FINITE COMMANDS" : "");
    s += line;
  }
  return s;
}

// The degradation plot, drawn by scripts/plot_stress.py from the JSON.
void plot(const std::string& json_path, const std::string& png_path) {
  const std::string script = std::string(EVADE_SOURCE_DIR) + "/scripts/plot_stress.py";
  const std::string cmd =
      "/usr/bin/python3 '" + script + "' '" + json_path + "' '" + png_path + "'";
  if (std::system(cmd.c_str()) != 0)
    throw CliError("--plot: " + script + " failed for " + png_path +
                   " (needs python3-matplotlib; the JSON is at " + json_path + ")");
}

}  // namespace

void register_stress(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "stress",
      "A controller under slower, older, lossy perception and beyond the training ranges");
  static StressArgs a;
  cmd->add_option("--controller", a.controller, "KIND[:ARG], as evade eval --controller")
      ->required();
  cmd->add_option("--dataset", a.dataset, "1d | 2d | 3d | combined (default combined)");
  cmd->add_flag("--full", a.full, "Full protocol per cell (10 seeds x 100; default 2 x 100)");
  cmd->add_option("--json", a.json_path, "Write every cell's rates as JSON");
  cmd->add_option("--plot", a.plot_path,
                  "Write the degradation plot (success and collision vs latency, a line per "
                  "rate, a panel per dropout) as PNG; needs --json or writes FILE.json beside");
  cmd->add_option("--threads", a.threads, "Worker threads (default 2)");
  cmd->add_option("--seed-base", a.seed_base, "First evaluation seed (default 1000000000)");
  cmd->add_option("--seeds", a.seeds, "Seeds per cell (default 2; 10 with --full)");
  cmd->add_option("--episodes", a.episodes, "Episodes per seed (default 100)");
  cmd->callback([] {
    EvalOptions o;
    if (!parse_dataset(a.dataset, &o.dataset))
      throw CliError("--dataset: unknown dataset '" + a.dataset +
                     "' (known: 1d, 2d, 3d, combined)");
    if (a.threads < 1) throw CliError("--threads: must be >= 1, got " + std::to_string(a.threads));
    if (a.seeds < 0) throw CliError("--seeds: must be >= 1, got " + std::to_string(a.seeds));
    if (a.episodes < 1)
      throw CliError("--episodes: must be >= 1, got " + std::to_string(a.episodes));
    o.seeds = a.seeds > 0 ? a.seeds : a.full ? spec::kEvalSeeds : 2;
    o.episodes = a.episodes;
    o.seed_base = a.seed_base;
    o.threads = a.threads;
    try {  // a bad controller is named before any work
      make_eval_controller(a.controller);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--controller: ") + e.what());
    }
    std::vector<StressCell> cells = grid();
    const auto model = SimModel::load();
    double wall = 0.0;
    for (size_t k = 0; k < cells.size(); ++k) {
      StressCell& c = cells[k];
      EvalOptions co = o;
      co.env.perception = parse_perception(c.perception);
      if (c.stress_ranges) co.ranges = stress_ranges();
      const EvalController controller = make_eval_controller(a.controller, co.env.perception);
      c.report = evaluate(controller.factory, co, model);
      wall += c.report.wall_time_s;
      std::fprintf(stderr, "[%2zu/%zu] %-9s %-36s success %5.1f  collision %5.1f  (%.1f s)\n",
                   k + 1, cells.size(), c.stress_ranges ? "stress" : "benchmark",
                   c.perception.c_str(), c.report.success.mean, c.report.collision.mean,
                   c.report.wall_time_s);
    }
    std::printf("%s — stress grid, dataset %s, benchmark v%d, %d seeds x %d episodes per cell\n",
                a.controller.c_str(), dataset_name(o.dataset), spec::kBenchmarkVersion, o.seeds,
                o.episodes);
    std::printf("%s  (%.1f s wall on %d thread%s)\n", table(cells).c_str(), wall, o.threads,
                o.threads == 1 ? "" : "s");
    std::string json_path = a.json_path;
    if (json_path.empty() && !a.plot_path.empty()) json_path = a.plot_path + ".json";
    if (!json_path.empty())
      write_file_atomic(json_path, stress_json(a, o, cells, wall).dump(1) + "\n");
    if (!a.plot_path.empty()) plot(json_path, a.plot_path);
  });
}

}  // namespace evade::cli
