// Fitting the APF parameters with Ceres Solver (`evade fit-apf`, docs/apf.md).
//
// Task fit (fit_apf): nonlinear least squares over the seven parameters in log space (positivity
// for free, admissible ranges as Ceres bounds), residuals from differentiable kinematic rollouts
// of training episodes (apf_rollout.hpp: saturated time-to-reach and contact residuals),
// derivatives by automatic differentiation (ceres::Jet through the templated APF, kinematics and
// capsule geometry). Several starts, screened from random candidates by the rollout cost; each
// fitted start is validated once in the MuJoCo evaluator on held-out seeds, and the best
// validation success rate (ties: fewer collisions, then lower fit cost) picks the final
// parameters. Deterministic for a seed and any thread count: single-threaded Ceres, rollouts
// writing disjoint residual slices, starts drawn from the project's Rng, a thread-count-
// independent evaluator.
//
// Imitation fit (fit_apf_imitation): least squares between the APF's command and recorded
// commands on recorded inputs (distilling another controller, or recovering the parameters of
// an APF from its own episodes, which the tests do).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apf/apf_rollout.hpp"
#include "evade/runtime/apf.hpp"
#include "sim/obstacle_motion.hpp"
#include "sim/sim_model.hpp"

namespace evade {

// Seed ranges of the tuners: training episodes (Ceres rollouts, TPE objective) and validation
// episodes (Ceres start selection). Both below the evaluation seeds (spec::kEvalSeedBase).
constexpr uint64_t kApfTrainSeedBase = 100000000ull;
constexpr uint64_t kApfValidationSeedBase = 200000000ull;

// Options of one local solve (Ceres-like: plain data, defaults that work).
struct ApfSolveOptions {
  int max_iterations = 25;
  double function_tolerance = 1e-5;
  bool nonmonotonic_steps = true;  // Ceres' use_nonmonotonic_steps (rough cost)
  // Stall stop: end the solve when the best cost fell by less than stall_decrease (relative)
  // over the last stall_iterations iterations (0 disables).
  int stall_iterations = 5;
  double stall_decrease = 1e-3;
  // Threads for the rollouts (one residual block, each episode its own slice: the result does
  // not depend on it); Ceres itself runs single-threaded.
  int threads = 1;
  bool verbose = false;  // Ceres' per-iteration log on stdout
};

struct ApfSolveResult {
  ApfParams<double> params;
  double initial_cost = 0.0;  // 0.5 * sum of squared residuals
  double final_cost = 0.0;
  int iterations = 0;
  std::string termination;  // Ceres' termination type and message
  bool usable = false;      // Ceres' IsSolutionUsable()
  double time_s = 0.0;
};

// One local Ceres solve of the rollout problem from `start` (clipped into the admissible range).
ApfSolveResult solve_apf_rollouts(const std::vector<ApfRolloutEpisode>& episodes,
                                  const ApfRolloutCost& cost, const ApfParams<double>& start,
                                  const ApfSolveOptions& options);

// Rollout cost (0.5 sum r^2) of p on the episodes, and how many succeed / collide in the model.
struct ApfRolloutStats {
  double cost = 0.0;
  int success = 0, collision = 0, running = 0;
};
class ThreadPool;
// pool: run the episodes in parallel (nullptr: on the calling thread); same result either way.
ApfRolloutStats apf_rollout_stats(const std::vector<ApfRolloutEpisode>& episodes,
                                  const ApfRolloutCost& cost, const ApfParams<double>& p,
                                  ThreadPool* pool = nullptr);

// One recorded control step for the imitation fit: APF inputs and the command that was sent.
struct ApfDemoStep {
  double q[ur5e::kNumJoints];
  double target[3];
  double centre[3];
  double radius;
  double velocity[3];
  double qdot[ur5e::kNumJoints];
};
ApfSolveResult fit_apf_imitation(const std::vector<ApfDemoStep>& demos,
                                 const ApfParams<double>& start, const ApfSolveOptions& options);

struct ApfFitOptions {
  Dataset dataset = Dataset::kCombined;
  // Rollout episodes: episodes 0..train_episodes-1 of seeds train_seed_base + 0..train_seeds-1.
  uint64_t train_seed_base = kApfTrainSeedBase;
  int train_seeds = 2;
  int train_episodes = 50;
  int horizon = 300;  // rollout steps (3 s)
  ApfRolloutCost cost;
  // Starts (= the validation budget): the `starts` lowest-cost of `screen` candidates (rollout
  // cost in double, no derivatives, no MuJoCo): the hand-picked parameters and log-uniform draws
  // within a factor start_spread of them (0: the whole admissible box), clipped to the admissible
  // range. screen = 0: no screening, the hand-picked parameters then the first draws.
  int starts = 16;
  // Warm starts, refined first and counted in `starts`: e.g. another dataset's fitted
  // parameters, so the fit can only gain from them (the best validated start is chosen).
  // warm_start_names label them in the report (e.g. the file names); may be empty.
  std::vector<ApfParams<double>> warm_starts;
  std::vector<std::string> warm_start_names;
  double start_spread = 0.0;
  int screen = 256;
  uint64_t seed = 1;
  ApfSolveOptions solve;
  // Validation: one MuJoCo evaluation per start, on held-out seeds.
  uint64_t validation_seed_base = kApfValidationSeedBase;
  int validation_seeds = 2;
  int validation_episodes = 100;
  int threads = 1;       // rollout and evaluator threads (results do not depend on it)
  bool progress = true;  // one line per start on stderr
};

struct ApfValidation {
  double success = 0.0, collision = 0.0, failure = 0.0;  // percent, mean over the seeds
  double episode_length = 0.0;
  double wall_time_s = 0.0;
};

struct ApfFitStart {
  ApfParams<double> initial;
  ApfSolveResult solve;
  ApfRolloutStats rollout_before, rollout_after;
  ApfValidation validation;
};

struct ApfFitSummary {
  std::vector<ApfFitStart> starts;
  int best = -1;
  ApfParams<double> params;        // the selected start's fitted parameters
  double fit_time_s = 0.0;         // episode precomputation, screening and all Ceres solves
  double screen_time_s = 0.0;      // of which the screening of the starts
  double validation_time_s = 0.0;  // all MuJoCo validations
  double wall_time_s = 0.0;        // the whole fit_apf call
  double cpu_time_s = 0.0;         // its CPU time (user + system, all threads)
  // A few lines per start and the choice (like ceres::Solver::Summary::BriefReport).
  std::string report() const;
};

// Throws std::invalid_argument on bad options (counts < 1, horizon < 1, spread < 1).
ApfFitSummary fit_apf(const ApfFitOptions& options, std::shared_ptr<const SimModel> model);

// The starts fit_apf refines (see ApfFitOptions::starts).
std::vector<ApfParams<double>> apf_fit_starts(const ApfFitOptions& options,
                                              const std::vector<ApfRolloutEpisode>& episodes);

// Precomputes the rollout episodes of the options' training seeds.
std::vector<ApfRolloutEpisode> apf_training_episodes(const ApfFitOptions& options);

// The parameter file for the fit (apf_params_file.hpp format with full provenance).
nlohmann::json apf_fit_to_json(const ApfFitOptions& options, const ApfFitSummary& summary);

// Validation of p in the MuJoCo evaluator (seeds base .. base + seeds - 1).
ApfValidation validate_apf(const ApfParams<double>& p, Dataset dataset, uint64_t seed_base,
                           int seeds, int episodes, int threads,
                           std::shared_ptr<const SimModel> model);

}  // namespace evade
