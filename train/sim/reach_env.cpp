#include "sim/reach_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"

namespace evade {

namespace {
// Where a disabled obstacle is parked: far below the floor, outside every influence radius.
constexpr double kParkedObstacle[3] = {0.0, 0.0, -10.0};
}  // namespace

double step_reward(const RewardWeights& w, double d, Outcome outcome, int steps) {
  double reward = w.alpha * std::pow(1.0 - d, 2 * w.n + 1);
  const double remaining = spec::kMaxSteps - steps;
  if (outcome == Outcome::kSuccess) reward += w.beta * remaining + w.gamma;
  if (is_collision(outcome)) reward -= w.delta * remaining;
  if (outcome == Outcome::kBoundary) reward -= w.epsilon * remaining;
  return reward;
}

double max_discounted_return(const RewardWeights& w, double discount) {
  // The per-step term is largest at d = 0 (weights are non-negative). An episode that ends at
  // step K earns sum_{k<K} discount^(k-1) r_running + discount^(K-1) r_end(K); a state later in
  // an episode has fewer steps left and a smaller terminal term, so this bounds every state.
  const Outcome ends[] = {Outcome::kSuccess, Outcome::kCollisionObstacle, Outcome::kBoundary,
                          Outcome::kTimeout};
  double best = -std::numeric_limits<double>::infinity();
  double running = 0.0, weight = 1.0;  // sum of the steps before K, discount^(K-1)
  for (int k = 1; k <= spec::kMaxSteps; ++k) {
    for (Outcome end : ends) best = std::max(best, running + weight * step_reward(w, 0.0, end, k));
    running += weight * step_reward(w, 0.0, Outcome::kRunning, k);
    weight *= discount;
  }
  return best;
}

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kSuccess:
      return "success";
    case Outcome::kCollisionObstacle:
      return "collision-obstacle";
    case Outcome::kCollisionSelf:
      return "collision-self";
    case Outcome::kCollisionFloor:
      return "collision-floor";
    case Outcome::kBoundary:
      return "boundary";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

ReachEnv::ReachEnv(std::shared_ptr<const SimModel> model, EnvOptions options)
    : options_(options), sim_(std::move(model)), perturbation_(Rng(0)) {}

void ReachEnv::reset(const EpisodeSpec& episode) {
  episode_ = episode;
  perturbation_ = episode_perturbation(episode_);
  obstacle_obs_rng_ = noise_rng(episode_, NoiseStream::kObstacleObservation);
  joint_obs_rng_ = noise_rng(episode_, NoiseStream::kJointObservation);
  action_rng_ = noise_rng(episode_, NoiseStream::kAction);
  sim_.reset(episode_.q0);
  sim_.set_target(episode_.target);
  steps_ = 0;
  outcome_ = Outcome::kRunning;
  return_ = 0.0;
  trajectory_.clear();
  update_obstacle();
  double clearance = 0.0;
  check_rules(&clearance);
  min_clearance_ = clearance;
  if (options_.record) {
    trajectory_.push_back({0,
                           {ee_[0], ee_[1], ee_[2]},
                           {obstacle_[0], obstacle_[1], obstacle_[2]},
                           {episode_.target[0], episode_.target[1], episode_.target[2]},
                           clearance});
  }
  observe();
}

void ReachEnv::update_obstacle() {
  if (!options_.obstacle) {
    for (int a = 0; a < 3; ++a) obstacle_[a] = kParkedObstacle[a];
  } else {
    episode_.motion.nominal_position(steps_ * spec::kControlDt, obstacle_);
    for (int a = 0; a < 3; ++a) obstacle_[a] += perturbation_.offset()[a];
  }
  sim_.set_obstacle(obstacle_, episode_.obstacle_radius);
}

void ReachEnv::observe() {
  double q[ur5e::kNumJoints];
  sim_.joint_positions(q);
  const double q_std = options_.observation_noise ? spec::kJointObsNoise : 0.0;
  const double c_std =
      options_.observation_noise && options_.obstacle ? spec::kObstacleObsNoise : 0.0;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    inputs_.q[j] = static_cast<float>(q[j] + q_std * joint_obs_rng_.normal());
  for (int a = 0; a < 3; ++a) {
    inputs_.target[a] = static_cast<float>(episode_.target[a]);
    inputs_.obstacle_centre[a] =
        static_cast<float>(obstacle_[a] + c_std * obstacle_obs_rng_.normal());
  }
  inputs_.obstacle_radius = static_cast<float>(episode_.obstacle_radius);
}

Outcome ReachEnv::check_rules(double* clearance) {
  double q[ur5e::kNumJoints];
  sim_.joint_positions(q);
  FkResult<double> fk;
  forward_kinematics(q, &fk);
  const Vec3<double> ee = fk.frame[ur5e::kNumJoints].p;
  ee_[0] = ee.x;
  ee_[1] = ee.y;
  ee_[2] = ee.z;
  Segment<double> seg[ur5e::kNumCapsules];
  capsule_segments(fk.frame, seg);
  const Vec3<double> centre{obstacle_[0], obstacle_[1], obstacle_[2]};
  *clearance = options_.obstacle ? obstacle_clearance(seg, centre, episode_.obstacle_radius) : 1e9;
  if (*clearance <= 0.0) return Outcome::kCollisionObstacle;
  if (self_clearance(seg) <= 0.0) return Outcome::kCollisionSelf;
  if (floor_clearance(seg) <= 0.0) return Outcome::kCollisionFloor;
  const Vec3<double> target{episode_.target[0], episode_.target[1], episode_.target[2]};
  if (norm_squared(ee - target) <= spec::kSuccessDistance * spec::kSuccessDistance)
    return Outcome::kSuccess;
  for (const Vec3<double>& p : fk.points) {
    const double v[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a)
      if (v[a] < spec::kBoundaryLo[a] || v[a] > spec::kBoundaryHi[a]) return Outcome::kBoundary;
  }
  return Outcome::kRunning;
}

StepResult ReachEnv::step_velocity(const double qdot[ur5e::kNumJoints]) {
  double action[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) action[j] = qdot[j] / spec::kActionScale;
  return step_action(action);
}

StepResult ReachEnv::step_action(const double action[ur5e::kNumJoints]) {
  if (outcome_ != Outcome::kRunning)
    throw std::logic_error("ReachEnv::step after the episode ended");
  double qdot[ur5e::kNumJoints];
  const double a_std = options_.action_noise ? spec::kActionNoise : 0.0;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot[j] = (action[j] + a_std * action_rng_.normal()) * spec::kActionScale;
  sim_.step_control(qdot);
  ++steps_;
  perturbation_.step();
  update_obstacle();

  double clearance = 0.0;
  Outcome outcome = check_rules(&clearance);
  if (clearance < min_clearance_) min_clearance_ = clearance;
  if (outcome == Outcome::kRunning && steps_ >= spec::kMaxSteps) outcome = Outcome::kTimeout;

  const double d = std::sqrt((ee_[0] - episode_.target[0]) * (ee_[0] - episode_.target[0]) +
                             (ee_[1] - episode_.target[1]) * (ee_[1] - episode_.target[1]) +
                             (ee_[2] - episode_.target[2]) * (ee_[2] - episode_.target[2]));
  const double reward = step_reward(options_.reward, d, outcome, steps_);
  return_ += reward;
  outcome_ = outcome;

  if (options_.record) {
    StepRecord r{steps_,
                 {ee_[0], ee_[1], ee_[2]},
                 {obstacle_[0], obstacle_[1], obstacle_[2]},
                 {episode_.target[0], episode_.target[1], episode_.target[2]},
                 clearance};
    trajectory_.push_back(r);
  }
  observe();
  return {reward, outcome};
}

void ReachEnv::save(BinaryWriter* w) const {
  w->put(episode_);
  w->put(perturbation_);
  w->put(obstacle_obs_rng_);
  w->put(joint_obs_rng_);
  w->put(action_rng_);
  w->put(inputs_);
  w->put(obstacle_);
  w->put(ee_);
  w->put(steps_);
  w->put(outcome_);
  w->put(return_);
  w->put(min_clearance_);
  sim_.save(w);
}

void ReachEnv::load(BinaryReader* r) {
  r->get_into(&episode_);
  r->get_into(&perturbation_);
  r->get_into(&obstacle_obs_rng_);
  r->get_into(&joint_obs_rng_);
  r->get_into(&action_rng_);
  r->get_into(&inputs_);
  r->get_array_fixed(obstacle_, 3);
  r->get_array_fixed(ee_, 3);
  steps_ = r->get<int>();
  outcome_ = r->get<Outcome>();
  return_ = r->get<double>();
  min_clearance_ = r->get<double>();
  trajectory_.clear();
  sim_.load(r);
}

}  // namespace evade
