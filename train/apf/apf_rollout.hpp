// Differentiable kinematic rollouts of benchmark episodes under the APF (the Ceres fit's model).
//
// The robot is integrated kinematically: per 100 Hz step the APF command (+ the episode's action
// noise) is clamped to +-pi, the servo command ramps toward it at 40 rad/s^2 in five 2 ms
// substeps (SimState's speedj-like limiter) and the joints follow the command exactly (the MuJoCo
// servos track it within a physics step, train/sim/mjcf.cpp). Everything that does not depend on
// the robot is precomputed once per episode from the same generators as ReachEnv, with the same
// random streams: the true obstacle path (nominal + perturbation), the observed centres, their
// velocity estimate (the runtime's float estimator) and the joint-observation and action noise.
// So a rollout sees exactly the inputs the MuJoCo episode would, as long as the trajectories agree.
//
// Residuals (H + 1 per episode), in a "ghost" rollout that goes on through contacts so that the
// cost is continuous in the parameters:
//   goal, per step t = 1..H:   w_goal / sqrt(H) * sat4(smax(|flange - target| - 0.05, 0) /
//   g_scale),
//                              zero once the flange has reached the target (success ends the
//                              episode)
//   contact, one per episode:  w_contact * sat2(smax(margin - softmin_t clearance_t, 0) / x_sat)
// clearance_t = smallest capsule-obstacle or capsule-floor surface distance at step t, the soft
// minimum runs over the steps before the target is reached; sat2(u) = u / (1 + u^2)^(1/2) and
// sat4(u) = u / (1 + u^4)^(1/4) saturate at 1. So an episode costs about
//   w_goal^2 / 2 * (time to reach / horizon)  if it succeeds,
//   w_goal^2 / 2                              if it times out (or takes longer than the horizon),
//   + w_contact^2 / 2                         if it touches the obstacle first,
// a smooth version of "count the lost episodes, and prefer early successes" (the shape of the
// reward's beta (T - t) and -delta (T - t)): a deep contact weighs no more than a near miss, and
// the gradient comes from the episodes that can still be turned.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "evade/runtime/apf.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "sim/task_sampler.hpp"

namespace evade {

// What a rollout needs from one episode; parameter-independent, so computed once.
struct ApfRolloutEpisode {
  double q0[ur5e::kNumJoints] = {};
  double ee_start[3] = {};  // flange at q0
  double target[3] = {};
  double radius = 0.0;
  int horizon = 0;                                      // steps H
  std::vector<std::array<double, 3>> obstacle;          // true centre after t steps, t = 0..H
  std::vector<std::array<float, 3>> observed_centre;    // controller input at step t, t = 0..H-1
  std::vector<std::array<float, 3>> observed_velocity;  // estimator output at step t
  std::vector<std::array<double, ur5e::kNumJoints>> joint_noise;  // added to q at step t [rad]
  std::vector<std::array<double, ur5e::kNumJoints>>
      action_noise;  // added to qdot at step t [rad/s]
};

// Precomputes the episode's first `horizon` steps, replaying ReachEnv's random streams.
// noise = false zeroes every observation and action noise (the obstacle perturbation stays).
ApfRolloutEpisode make_rollout_episode(const EpisodeSpec& episode, int horizon, bool noise = true);

struct ApfRolloutCost {
  double w_goal = 1.0;           // weight of the goal residuals (dimensionless)
  double goal_scale = 0.1;       // [m] g_scale: distance beyond which "not there" saturates
  double w_contact = 1.0;        // weight of the contact residual (dimensionless)
  double margin = 0.02;          // [m] clearance under which the contact residual acts
  double contact_sat = 0.03;     // [m] saturation x_sat of the contact residual
  double softmin_width = 0.005;  // [m] temperature of the soft minimum over time
  double smoothing = 0.01;       // [m] width of the smooth max(., 0)
};

// Number of residuals apf_rollout writes for an episode.
inline int apf_rollout_num_residuals(const ApfRolloutEpisode& ep) {
  return ep.horizon + 1;
}

// Outcome of a rollout in the kinematic model (its own rules, like ReachEnv's).
enum class RolloutOutcome { kRunning, kSuccess, kCollision };

struct ApfRolloutInfo {
  RolloutOutcome outcome = RolloutOutcome::kRunning;  // the episode's: first of contact / success
  int steps = 0;                                      // step of that event (horizon if none)
  int reached = 0;             // step the flange reached the target, through contacts (0: never)
  double min_clearance = 1e9;  // [m] before the event
};

namespace rollout_detail {

template <class T>
inline T smax0(const T& x, double width) {
  using std::sqrt;
  return T(0.5) * (x + sqrt(x * x + T(width * width)));
}

inline double scalar(double x) {
  return x;
}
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
  local.steps = ep.horizon;
  if (q_log) q_log->assign(1, {ep.q0[0], ep.q0[1], ep.q0[2], ep.q0[3], ep.q0[4], ep.q0[5]});
  if (cmd_log) cmd_log->clear();
  const T goal_weight = T(cost.w_goal / std::sqrt(static_cast<double>(ep.horizon)));
  std::vector<T> clearances;  // until the target is reached, for the soft minimum
  clearances.reserve(ep.horizon);
  double min_seen = 1e9;
  for (int t = 0; t < ep.horizon; ++t) {
    if (local.reached) {
      if (residuals) residuals[t] = T(0);
      continue;
    }
    // The controller's view: noisy joints, observed centre and its velocity estimate.
    T q_obs[kJ], cmd[kJ];
    for (int j = 0; j < kJ; ++j) q_obs[j] = q[j] + T(ep.joint_noise[t][j]);
    const T centre[3] = {T(ep.observed_centre[t][0]), T(ep.observed_centre[t][1]),
                         T(ep.observed_centre[t][2])};
    const T vel[3] = {T(ep.observed_velocity[t][0]), T(ep.observed_velocity[t][1]),
                      T(ep.observed_velocity[t][2])};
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
    if (residuals) {
      const T u = smax0(dist - T(spec::kSuccessDistance), cost.smoothing) / T(cost.goal_scale);
      const T u2 = u * u;
      residuals[t] = goal_weight * u / sqrt(sqrt(T(1) + u2 * u2));
    }
    clearances.push_back(clearance);
    if (scalar(clearance) < min_seen) min_seen = scalar(clearance);
    const bool running = local.outcome == RolloutOutcome::kRunning;
    if (running && scalar(clearance) < local.min_clearance) local.min_clearance = scalar(clearance);
    if (scalar(clearance) <= 0.0) {  // contact (ReachEnv checks it before success)
      if (running) {
        local.outcome = RolloutOutcome::kCollision;
        local.steps = t + 1;
      }
    } else if (scalar(dist) <= spec::kSuccessDistance) {
      if (running) {
        local.outcome = RolloutOutcome::kSuccess;
        local.steps = t + 1;
      }
      local.reached = t + 1;
    }
  }
  if (residuals) {
    // softmin = m - w log sum exp(-(c_t - m) / w), shifted by the smallest value m for range.
    using std::exp;
    using std::log;
    const double w = cost.softmin_width;
    T sum(0);
    for (const T& ct : clearances) sum = sum + exp(-(ct - T(min_seen)) / T(w));
    const T softmin = clearances.empty() ? T(1e9) : T(min_seen) - T(w) * log(sum);
    const T x = smax0(T(cost.margin) - softmin, cost.smoothing);
    const T u = x / T(cost.contact_sat);
    residuals[ep.horizon] = T(cost.w_contact) * u / sqrt(T(1) + u * u);
  }
  if (info) *info = local;
}

}  // namespace evade
