// Differentiable kinematic rollouts of benchmark episodes under the APF (the Ceres fit's model).
//
// The robot is integrated kinematically: per 100 Hz step the APF command (+ the episode's action
// noise) is clamped to +-pi, the servo command ramps toward it at 40 rad/s^2 in five 2 ms
// substeps (SimState's speedj-like limiter) and the joints follow the command exactly (the MuJoCo
// servos track it within a physics step, train/src/mjcf.cpp). Everything that does not depend on
// the robot is precomputed once per episode from the same generators as ReachEnv, with the same
// random streams: the true obstacle path (nominal + perturbation), the observed centres, their
// velocity estimate (the runtime's float estimator) and the joint-observation and action noise.
// So a rollout sees exactly the inputs the MuJoCo episode would, as long as the trajectories agree.
//
// Residuals per step t = 1..H (2 per step): goal  w_goal * smax(|flange - target| - 0.05, 0)
//                                         barrier w_barrier * smax(margin - clearance, 0)
// with clearance the smallest capsule-obstacle (and capsule-floor) surface distance. The rollout
// ends like the episode: at success the remaining residuals are zero; at a collision the state
// freezes and its residuals repeat to the horizon (the -delta (T - t) of the reward).
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "evade/runtime/apf.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/train/task_sampler.hpp"

namespace evade {

// What a rollout needs from one episode; parameter-independent, so computed once.
struct ApfRolloutEpisode {
  double q0[ur5e::kNumJoints] = {};
  double target[3] = {};
  double radius = 0.0;
  int horizon = 0;                                       // steps H
  std::vector<std::array<double, 3>> obstacle;           // true centre after t steps, t = 0..H
  std::vector<std::array<float, 3>> observed_centre;     // controller input at step t, t = 0..H-1
  std::vector<std::array<float, 3>> observed_velocity;   // estimator output at step t
  std::vector<std::array<double, ur5e::kNumJoints>> joint_noise;   // added to q at step t [rad]
  std::vector<std::array<double, ur5e::kNumJoints>> action_noise;  // added to qdot at step t [rad/s]
};

// Precomputes the episode's first `horizon` steps, replaying ReachEnv's random streams.
// noise = false zeroes every observation and action noise (the obstacle perturbation stays).
ApfRolloutEpisode make_rollout_episode(const EpisodeSpec& episode, int horizon, bool noise = true);

struct ApfRolloutCost {
  double w_goal = 1.0;      // [1/m] weight of the goal residual
  double w_barrier = 10.0;  // [1/m] weight of the clearance barrier
  double margin = 0.03;     // [m] clearance under which the barrier acts
  double smoothing = 0.01;  // [m] width of the smooth max(., 0) in both residuals
};

// Number of residuals apf_rollout writes for an episode.
inline int apf_rollout_num_residuals(const ApfRolloutEpisode& ep) { return 2 * ep.horizon; }

// Outcome of a rollout in the kinematic model (its own rules, like ReachEnv's).
enum class RolloutOutcome { kRunning, kSuccess, kCollision };

struct ApfRolloutInfo {
  RolloutOutcome outcome = RolloutOutcome::kRunning;
  int steps = 0;                 // steps until it ended (horizon if running)
  double min_clearance = 1e9;    // [m]
};

namespace rollout_detail {

template <class T>
inline T smax0(const T& x, double width) {
  using std::sqrt;
  return T(0.5) * (x + sqrt(x * x + T(width * width)));
}

inline double scalar(double x) { return x; }
template <class J>
inline double scalar(const J& x) {
  return x.a;  // ceres::Jet
}

}  // namespace rollout_detail

// Rolls the episode out under APF parameters p; writes apf_rollout_num_residuals(ep) residuals
// (if residuals != nullptr) and, optionally, the per-step joint angles (H+1 entries) and APF
// commands (H entries) in double for the imitation fits and tests.
template <class T>
void apf_rollout(const ApfParams<T>& p, const ApfRolloutEpisode& ep, const ApfRolloutCost& cost,
                 T* residuals, ApfRolloutInfo* info = nullptr,
                 std::vector<std::array<double, ur5e::kNumJoints>>* q_log = nullptr,
                 std::vector<std::array<double, ur5e::kNumJoints>>* cmd_log = nullptr) {
  using rollout_detail::scalar;
  using rollout_detail::smax0;
  using std::sqrt;
  constexpr int kJ = ur5e::kNumJoints;
  T q[kJ], servo[kJ];
  for (int j = 0; j < kJ; ++j) {
    q[j] = T(ep.q0[j]);
    servo[j] = T(0);
  }
  const T target[3] = {T(ep.target[0]), T(ep.target[1]), T(ep.target[2])};
  const T radius(ep.radius);
  const double max_delta = spec::kMaxJointAccel * spec::kPhysicsDt;
  ApfRolloutInfo local;
  if (q_log) q_log->assign(1, {ep.q0[0], ep.q0[1], ep.q0[2], ep.q0[3], ep.q0[4], ep.q0[5]});
  if (cmd_log) cmd_log->clear();
  T frozen_goal(0), frozen_barrier(0);
  for (int t = 0; t < ep.horizon; ++t) {
    T* r = residuals ? residuals + 2 * t : nullptr;
    if (local.outcome == RolloutOutcome::kSuccess) {
      if (r) r[0] = r[1] = T(0);
      continue;
    }
    if (local.outcome == RolloutOutcome::kCollision) {
      if (r) {
        r[0] = frozen_goal;
        r[1] = frozen_barrier;
      }
      continue;
    }
    // The controller's view: noisy joints, observed centre and its velocity estimate.
    T q_obs[kJ], cmd[kJ];
    for (int j = 0; j < kJ; ++j) q_obs[j] = q[j] + T(ep.joint_noise[t][j]);
    const T centre[3] = {T(ep.observed_centre[t][0]), T(ep.observed_centre[t][1]), T(ep.observed_centre[t][2])};
    const T vel[3] = {T(ep.observed_velocity[t][0]), T(ep.observed_velocity[t][1]), T(ep.observed_velocity[t][2])};
    apf_joint_velocity(p, q_obs, target, centre, radius, vel, cmd);
    if (cmd_log) {
      std::array<double, kJ> c;
      for (int j = 0; j < kJ; ++j) c[j] = scalar(cmd[j]);
      cmd_log->push_back(c);
    }
    // Executed: + action noise, clamp to the speed limit, rate-limited servo, exact tracking.
    for (int j = 0; j < kJ; ++j) {
      T target_speed = cmd[j] + T(ep.action_noise[t][j]);
      if (target_speed > T(spec::kMaxJointSpeed)) target_speed = T(spec::kMaxJointSpeed);
      if (target_speed < T(-spec::kMaxJointSpeed)) target_speed = T(-spec::kMaxJointSpeed);
      for (int s = 0; s < spec::kSubsteps; ++s) {
        T delta = target_speed - servo[j];
        if (delta > T(max_delta)) delta = T(max_delta);
        if (delta < T(-max_delta)) delta = T(-max_delta);
        servo[j] = servo[j] + delta;
        q[j] = q[j] + servo[j] * T(spec::kPhysicsDt);
      }
    }
    if (q_log) {
      std::array<double, kJ> qq;
      for (int j = 0; j < kJ; ++j) qq[j] = scalar(q[j]);
      q_log->push_back(qq);
    }
    // Rules on the true state after the step.
    Frame<T> frame[ur5e::kNumLinks];
    link_frames(q, frame);
    Segment<T> seg[ur5e::kNumCapsules];
    capsule_segments(frame, seg);
    const Vec3<T> c{T(ep.obstacle[t + 1][0]), T(ep.obstacle[t + 1][1]), T(ep.obstacle[t + 1][2])};
    T clearance = obstacle_clearance(seg, c, radius);
    const T floor = floor_clearance(seg);
    if (floor < clearance) clearance = floor;
    const Vec3<T> flange = frame[ur5e::kNumJoints].p;
    const Vec3<T> err{flange.x - target[0], flange.y - target[1], flange.z - target[2]};
    const T dist = sqrt(norm_squared(err) + T(1e-12));
    const T goal = T(cost.w_goal) * smax0(dist - T(spec::kSuccessDistance), cost.smoothing);
    const T barrier = T(cost.w_barrier) * smax0(T(cost.margin) - clearance, cost.smoothing);
    if (r) {
      r[0] = goal;
      r[1] = barrier;
    }
    local.steps = t + 1;
    if (scalar(clearance) < local.min_clearance) local.min_clearance = scalar(clearance);
    if (scalar(clearance) <= 0.0) {
      local.outcome = RolloutOutcome::kCollision;
      frozen_goal = goal;
      frozen_barrier = barrier;
    } else if (scalar(dist) <= spec::kSuccessDistance) {
      local.outcome = RolloutOutcome::kSuccess;
    }
  }
  if (info) *info = local;
}

}  // namespace evade
