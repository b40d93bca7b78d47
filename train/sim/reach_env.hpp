// ReachEnv: one benchmark episode in MuJoCo (shared/benchmark.md, "Episode", "Reward").
//
// Per 100 Hz step: the action (+ N(0, 0.02) action noise) is scaled to a joint velocity target,
// the robot is simulated for 5 physics steps through the speedj-like limiter, the obstacle moves
// along its perturbed path, and the episode rules are checked on the true state in this order:
// collision (obstacle, self, floor), success, boundary, timeout. The controller then sees the
// next noisy observation (joint angles + N(0, 0.002), obstacle centre + N(0, 0.005)).
#pragma once

#include <memory>
#include <vector>

#include "evade/runtime/observation.hpp"
#include "sim/rng.hpp"
#include "sim/sim_state.hpp"
#include "sim/task_sampler.hpp"

namespace evade {

enum class Outcome {
  kRunning,
  kSuccess,
  kCollisionObstacle,
  kCollisionSelf,
  kCollisionFloor,
  kBoundary,
  kTimeout,
};
// "running", "success", "collision-obstacle", "collision-self", "collision-floor", "boundary",
// "timeout".
const char* outcome_name(Outcome outcome);
inline bool is_collision(Outcome o) {
  return o == Outcome::kCollisionObstacle || o == Outcome::kCollisionSelf ||
         o == Outcome::kCollisionFloor;
}
inline bool is_failure(Outcome o) {
  return o == Outcome::kBoundary || o == Outcome::kTimeout;
}

// Paper eq. 3: alpha (1 - d)^(2n+1) every step; + beta (T - t) + gamma on success;
// - delta (T - t) on collision; - epsilon (T - t) on boundary violation. Training configuration.
struct RewardWeights {
  double alpha = 1.0;
  int n = 1;
  double beta = 1.0;
  double gamma = 100.0;
  double delta = 1.0;
  double epsilon = 1.0;
};

// Eq. 3 for one control step: d is the EE-target distance after the step, steps the number of
// steps taken so far (the step's own included), outcome the rule check's verdict.
double step_reward(const RewardWeights& w, double d, Outcome outcome, int steps);

// The largest discounted return any episode can earn from any state: every step at d = 0 and
// the best terminal outcome at the best step. TD targets above it are over-estimates.
double max_discounted_return(const RewardWeights& w, double discount);

struct EnvOptions {
  bool obstacle = true;  // false: the obstacle is parked far away (reachability checks)
  bool observation_noise = true;
  bool action_noise = true;
  RewardWeights reward;
  bool record = false;  // keep a per-step trajectory (evade eval --record)
};

// One recorded control step (true state after the step).
struct StepRecord {
  int step;
  double ee[3];
  double obstacle[3];
  double target[3];
  double clearance;
};

struct StepResult {
  double reward;
  Outcome outcome;  // kRunning until the episode ends
};

class ReachEnv {
 public:
  ReachEnv(std::shared_ptr<const SimModel> model, EnvOptions options);

  void reset(const EpisodeSpec& episode);
  // What the controller sees this cycle (noisy inputs, float as on the robot).
  const RawInputs& inputs() const { return inputs_; }
  // Steps with an action in [-1, 1]^6 (policy units).
  StepResult step_action(const double action[ur5e::kNumJoints]);
  // Steps with a joint velocity command [rad/s] (classical controllers): action = qdot / pi.
  StepResult step_velocity(const double qdot[ur5e::kNumJoints]);

  const EpisodeSpec& episode() const { return episode_; }
  int steps() const { return steps_; }
  Outcome outcome() const { return outcome_; }
  double episode_return() const { return return_; }
  // Smallest obstacle clearance of the true robot so far [m] (negative after a collision).
  double min_clearance() const { return min_clearance_; }
  const double* obstacle_position() const { return obstacle_; }
  const double* ee_position() const { return ee_; }
  const std::vector<StepRecord>& trajectory() const { return trajectory_; }
  const SimState& sim() const { return sim_; }

  // Exact episode state for checkpoints (not the recorded trajectory).
  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

 private:
  void update_obstacle();
  void observe();
  Outcome check_rules(double* clearance);

  EnvOptions options_;
  SimState sim_;
  EpisodeSpec episode_;
  Perturbation perturbation_;
  Rng obstacle_obs_rng_{0}, joint_obs_rng_{0}, action_rng_{0};
  RawInputs inputs_ = {};
  double obstacle_[3] = {};
  double ee_[3] = {};
  int steps_ = 0;
  Outcome outcome_ = Outcome::kRunning;
  double return_ = 0.0;
  double min_clearance_ = 0.0;
  std::vector<StepRecord> trajectory_;
};

}  // namespace evade
