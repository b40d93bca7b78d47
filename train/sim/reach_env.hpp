// ReachEnv: one benchmark episode in MuJoCo (shared/benchmark.md version 2, "Episode", "Reward").
//
// Per 100 Hz step: the action (+ N(0, 0.02) action noise) is scaled to a joint velocity target
// and the robot is simulated for 5 physics steps through the speedj-like limiter. After every
// physics step the obstacle is moved to its perturbed path at that instant (nominal path at the
// substep's time + the perturbation offset interpolated linearly between its control-step
// values) and the contact rules are checked on the true state: obstacle, self, floor (v2,
// item 1); the first contact ends the episode with a ContactReport (v2, item 3). After the last
// substep: success, boundary, timeout. The controller then sees the next noisy observation:
// joint angles + N(0, 0.002), and the obstacle as the perception profile measures it (v2, item
// 4; sim/perception.hpp): under `ideal`, the centre + N(0, 0.005) at every step, as version 1.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/observation.hpp"
#include "sim/perception.hpp"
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

// Benchmark v2, item 3: what a collision touched, when, and how fast.
enum class ContactKind : uint8_t { kObstacle, kSelf, kFloor };
const char* contact_kind_name(ContactKind kind);  // "obstacle", "self", "floor"

struct ContactReport {
  ContactKind kind;
  int capsule;        // robot geometry touched (index into ur5e::kCapsules)
  int other_capsule;  // self-collision: the other capsule; -1 otherwise
  int step;           // control step it happened in (1-based: the episode's step count)
  int substep;        // physics substep within that step, 1 .. spec::kSubsteps
  double time;        // [s] since the episode start
  double depth;       // clearance at that substep [m] (<= 0)
  double point[3];    // contact point on the robot's surface, world frame
  // [m/s] the robot's speed at the contact point (self: the faster of the two links there).
  double robot_speed;
  // [m/s] |v_obstacle - v_robot| at the contact point (self: between the two links; floor: the
  // robot's speed).
  double relative_speed;
  bool moving;  // robot_speed > spec::kMovingContactSpeed, otherwise "standstill"
};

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
  PerceptionSpec perception;  // how the obstacle is measured (v2, item 4); default ideal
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
  // This episode's perception (the profile's ranges drawn).
  const PerceptionConfig& perception() const { return perception_.config(); }
  // Steps with an action in [-1, 1]^6 (policy units).
  StepResult step_action(const double action[ur5e::kNumJoints]);
  // Steps with a joint velocity command [rad/s] (classical controllers): action = qdot / pi.
  StepResult step_velocity(const double qdot[ur5e::kNumJoints]);

  const EpisodeSpec& episode() const { return episode_; }
  int steps() const { return steps_; }
  Outcome outcome() const { return outcome_; }
  double episode_return() const { return return_; }
  // Smallest obstacle clearance of the true robot so far, over every physics substep [m]
  // (negative after a collision).
  double min_clearance() const { return min_clearance_; }
  // The collision's report, or nullptr while the episode has none.
  const ContactReport* contact() const { return has_contact_ ? &contact_ : nullptr; }
  const double* obstacle_position() const { return obstacle_; }
  const double* ee_position() const { return ee_; }
  const std::vector<StepRecord>& trajectory() const { return trajectory_; }
  const SimState& sim() const { return sim_; }

  // Exact episode state for checkpoints (not the recorded trajectory).
  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

 private:
  // True obstacle centre at physics substep `substep` (0 .. kSubsteps) of control step `step`,
  // the perturbation offset interpolated between off0 (start of the step) and off1 (end).
  void place_obstacle(int step, int substep, const double off0[3], const double off1[3]);
  void observe();
  // Contact rules on the true state; on a collision fills contact_ (time stamps by the caller).
  Outcome check_contacts(const FkResult<double>& fk, double* clearance);
  // Success and boundary rules (control steps only).
  Outcome check_goal_and_boundary(const FkResult<double>& fk) const;
  void true_fk(FkResult<double>* fk);  // and ee_

  EnvOptions options_;
  SimState sim_;
  EpisodeSpec episode_;
  Perturbation perturbation_;
  Rng joint_obs_rng_{0}, action_rng_{0};
  ObstaclePerception perception_;
  RawInputs inputs_ = {};
  double obstacle_[3] = {};
  double ee_[3] = {};
  int steps_ = 0;
  Outcome outcome_ = Outcome::kRunning;
  double return_ = 0.0;
  double min_clearance_ = 0.0;
  // Obstacle velocity over the current step [m/s] (nominal + interpolated offset's slope).
  double obstacle_velocity_[3] = {};
  bool has_contact_ = false;
  ContactReport contact_ = {};
  std::vector<StepRecord> trajectory_;
};

}  // namespace evade
