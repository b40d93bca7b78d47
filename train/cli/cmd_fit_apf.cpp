// evade fit-apf --dataset 1d|2d|3d|combined --out models/apf_DATASET.json [--budget N] [...]
// Fits the APF parameters with Ceres (train/apf_fit.hpp, docs/apf.md) and writes the parameter
// file. `evade fit-apf --describe-params` prints the parameter space (names, units, ranges,
// hand-picked values) as JSON, the one source the Optuna driver reads.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apf/apf_fit.hpp"
#include "apf/apf_params_file.hpp"
#include "commands.hpp"
#include "output_file.hpp"

namespace evade::cli {

namespace {

struct FitApfArgs {
  std::string dataset;
  std::string out;
  int budget = 16;
  std::vector<std::string> warm_starts;
  unsigned long long seed = 1;
  int train_seeds = 2;
  int train_episodes = 50;
  int horizon = 300;
  int max_iterations = 25;
  int val_seeds = 2;
  int val_episodes = 100;
  int threads = 2;
  double w_contact = ApfRolloutCost().w_contact;
  double margin = ApfRolloutCost().margin;
  double spread = 0.0;
  int screen = 256;
  bool describe = false;
  bool quiet = false;
};

nlohmann::json describe_params() {
  nlohmann::json j;
  j["params"] = nlohmann::json::array();
  for (const ApfParamInfo& info : kApfParamInfo)
    j["params"].push_back({{"name", info.name},
                           {"unit", info.unit},
                           {"lower", info.lower},
                           {"upper", info.upper},
                           {"hand_picked", info.hand_picked}});
  j["train_seed_base"] = kApfTrainSeedBase;
  j["validation_seed_base"] = kApfValidationSeedBase;
  return j;
}

void require_positive(int v, const char* flag) {
  if (v < 1) throw CliError(std::string(flag) + ": must be >= 1, got " + std::to_string(v));
}

}  // namespace

void register_fit_apf(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("fit-apf", "Fit the APF parameters with Ceres (rollouts + validation)");
  static FitApfArgs a;
  cmd->add_option("--dataset", a.dataset, "1d | 2d | 3d | combined");
  cmd->add_option("--out", a.out, "Parameter file to write (models/apf_DATASET.json)");
  cmd->add_option("--budget", a.budget, "Starts = MuJoCo validation evaluations (default 16)");
  cmd->add_option("--warm-start", a.warm_starts,
                  "APF parameter file refined as a first start (repeatable; counts in --budget)");
  cmd->add_option("--seed", a.seed, "Seed of the random starts (default 1)");
  cmd->add_option("--train-seeds", a.train_seeds, "Training seeds from 100000000 (default 2)");
  cmd->add_option("--train-episodes", a.train_episodes,
                  "Rollout episodes per training seed (default 50)");
  cmd->add_option("--horizon", a.horizon, "Rollout steps (default 300 = 3 s)");
  cmd->add_option("--max-iterations", a.max_iterations, "Ceres iterations per start (default 25)");
  cmd->add_option("--val-seeds", a.val_seeds, "Validation seeds from 200000000 (default 2)");
  cmd->add_option("--val-episodes", a.val_episodes, "Validation episodes per seed (default 100)");
  cmd->add_option("--threads", a.threads, "Evaluator threads for the validations (default 2)");
  cmd->add_option("--w-contact", a.w_contact,
                  "Weight of the per-episode contact residual (default 1)");
  cmd->add_option("--margin", a.margin,
                  "Clearance under which the contact residual acts [m] (default 0.02)");
  cmd->add_option(
      "--spread", a.spread,
      "Start candidates: factor around the hand-picked values, 0 = whole box (default 0)");
  cmd->add_option("--screen", a.screen,
                  "Start candidates screened by rollout cost (default 256; 0 = no screening)");
  cmd->add_flag("--describe-params", a.describe, "Print the parameter space as JSON and exit");
  cmd->add_flag("--quiet", a.quiet, "No per-start progress on stderr");
  cmd->callback([] {
    if (a.describe) {
      std::printf("%s\n", describe_params().dump(1).c_str());
      return;
    }
    ApfFitOptions o;
    if (a.dataset.empty()) throw CliError("--dataset is required");
    if (!parse_dataset(a.dataset, &o.dataset))
      throw CliError("--dataset: unknown dataset '" + a.dataset +
                     "' (known: 1d, 2d, 3d, combined)");
    if (a.out.empty()) throw CliError("--out is required");
    require_positive(a.budget, "--budget");
    require_positive(a.train_seeds, "--train-seeds");
    require_positive(a.train_episodes, "--train-episodes");
    require_positive(a.horizon, "--horizon");
    require_positive(a.max_iterations, "--max-iterations");
    require_positive(a.val_seeds, "--val-seeds");
    require_positive(a.val_episodes, "--val-episodes");
    require_positive(a.threads, "--threads");
    if (!(a.w_contact >= 0)) throw CliError("--w-contact: must be >= 0");
    if (!(a.margin >= 0)) throw CliError("--margin: must be >= 0");
    if (!(a.spread >= 1 || a.spread == 0)) throw CliError("--spread: must be >= 1, or 0");
    if (a.screen < 0) throw CliError("--screen: must be >= 0");
    o.starts = a.budget;
    if (static_cast<int>(a.warm_starts.size()) > a.budget)
      throw CliError("--warm-start: " + std::to_string(a.warm_starts.size()) +
                     " files exceed --budget " + std::to_string(a.budget));
    for (const std::string& path : a.warm_starts) {
      o.warm_starts.push_back(load_apf_param_file(path).params);  // errors name the file
      o.warm_start_names.push_back(path);
    }
    o.seed = a.seed;
    o.train_seeds = a.train_seeds;
    o.train_episodes = a.train_episodes;
    o.horizon = a.horizon;
    o.solve.max_iterations = a.max_iterations;
    o.validation_seeds = a.val_seeds;
    o.validation_episodes = a.val_episodes;
    o.threads = a.threads;
    o.cost.w_contact = a.w_contact;
    o.cost.margin = a.margin;
    o.start_spread = a.spread;
    o.screen = a.screen;
    o.progress = !a.quiet;
    const ApfFitSummary summary = fit_apf(o, SimModel::load());
    std::printf("%s", summary.report().c_str());
    write_file_atomic(a.out, apf_fit_to_json(o, summary).dump(1) + "\n");
    std::printf("wrote %s\n", a.out.c_str());
  });
}

}  // namespace evade::cli
