// Evaluator: the benchmark's evaluation protocol (shared/benchmark.md, "Evaluation protocol").
// Per dataset, `seeds` seeds x `episodes` episodes; episode k of seed s is sampled from
// episode_rng(s, k), so results are identical for any thread count. Rates are reported as mean
// and sample standard deviation over seeds, as in the paper's Table II.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "eval/fault_injection.hpp"
#include "sim/reach_env.hpp"

namespace evade {

struct EvalOptions {
  Dataset dataset = Dataset::kCombined;
  int seeds = spec::kEvalSeeds;
  int episodes = spec::kEvalEpisodes;
  uint64_t seed_base = spec::kEvalSeedBase;
  int threads = 2;
  EnvOptions env;  // env.record keeps every episode's trajectory
  // Injected faults (evade eval --faults; eval/fault_injection.hpp); empty: none.
  std::vector<FaultSpec> faults;
  // Episode ranges: Table I, or the stress ranges (evade stress; benchmark v2, item 5).
  SamplerRanges ranges;
};

struct EpisodeResult {
  uint64_t seed;
  int index;
  MotionType type;
  Outcome outcome;
  int steps;
  double min_clearance;
  double episode_return;
  bool has_contact;                    // a collision, with its report in `contact`
  ContactReport contact;               // benchmark v2, item 3
  std::vector<StepRecord> trajectory;  // empty unless recording
};

struct SeedRates {
  uint64_t seed;
  double success, collision, failure;  // percent
  // collision = collision_moving + collision_standstill (benchmark v2, item 3), percent
  double collision_moving, collision_standstill;
  double episode_length;  // mean steps
};

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation over seeds (0 for one seed)
};

struct EvalReport {
  EvalOptions options;
  std::vector<EpisodeResult> episodes;  // seed-major, then episode index
  std::vector<SeedRates> seeds;
  MeanStd success, collision, failure, episode_length;
  MeanStd collision_moving, collision_standstill;
  double wall_time_s = 0.0;
  double env_steps_per_s = 0.0;
  // With faults: cycles in which each kind was active, over all episodes.
  long long fault_cycles[kNumFaultKinds] = {};
  long long total_cycles = 0;
  // Command entries the controller gave as NaN or infinite (the environment holds the previous
  // command then); a controller fit for a robot never does.
  long long nonfinite_commands = 0;
};

// Throws std::invalid_argument for seeds < 1, episodes < 1 or threads < 1.
EvalReport evaluate(const ControllerFactory& factory, const EvalOptions& options,
                    std::shared_ptr<const SimModel> model);

// Fills the report's per-seed rates, summary, env_steps_per_s and total_cycles from its episodes
// (options.seeds x options.episodes of them, seed-major; std::invalid_argument otherwise):
// evaluate() does, and evade-ursim for the episodes a robot ran.
void summarise_episodes(EvalReport* report);

// The Table II block: success / collision / failure % (mean +- std) and mean episode length.
std::string format_table(const EvalReport& report, const std::string& title);

}  // namespace evade
