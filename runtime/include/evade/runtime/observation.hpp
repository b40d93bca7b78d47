// The observation builder: raw inputs -> the policy's observation vector, in float.
//
// This is the one definition of every layout (observation_layout.hpp). The training environment,
// the reference evaluator and the generated inference code all call it, so the policy sees the
// same bits in training and on the robot. Heap-free; the caller owns ObsState.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>

#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/observation_layout.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

// What a controller is given every cycle (already noisy in the benchmark): measured joint
// angles [rad], target position, observed obstacle centre [m] and radius [m], base frame.
struct RawInputs {
  float q[ur5e::kNumJoints];
  float target[3];
  float obstacle_centre[3];
  float obstacle_radius;
};

// Obstacle velocity estimate: least-squares slope over the last kVelocityWindow observed centres
// (a fixed FIR filter). With 5 mm observation noise at 100 Hz its noise is ~0.08 m/s per axis
// and its lag (kVelocityWindow - 1) / 2 periods.
constexpr int kVelocityWindow = 8;
constexpr float kObsDt = 0.01f;

// Per-controller state the richer layouts need. Zero-initialise with obs_state_reset().
struct ObsState {
  float centre_history[kVelocityWindow][3];  // ring buffer of observed centres
  int history_len;                           // valid entries (saturates at the window)
  int history_head;                          // index of the newest entry
  float prev_action[kActionDim];             // last action in [-1, 1] (zero at start)
};

inline void obs_state_reset(ObsState* s) {
  for (int i = 0; i < kVelocityWindow; ++i)
    s->centre_history[i][0] = s->centre_history[i][1] = s->centre_history[i][2] = 0.0f;
  s->history_len = 0;
  s->history_head = kVelocityWindow - 1;
  for (int j = 0; j < kActionDim; ++j) s->prev_action[j] = 0.0f;
}

// Remembers the action the controller sent (call once per cycle, after the policy).
inline void obs_state_record_action(ObsState* s, const float action[kActionDim]) {
  for (int j = 0; j < kActionDim; ++j) s->prev_action[j] = action[j];
}

// Pushes the observed centre and returns the velocity estimate. Until the window is full the
// slope is fitted over the samples there are (zero for a single sample).
inline void obs_update_velocity(ObsState* s, const float centre[3], float velocity[3]) {
  s->history_head = (s->history_head + 1) % kVelocityWindow;
  for (int a = 0; a < 3; ++a) s->centre_history[s->history_head][a] = centre[a];
  if (s->history_len < kVelocityWindow) ++s->history_len;
  const int n = s->history_len;
  // Sample i (0 = oldest) sits at time i * dt; slope = sum (i - m) x_i / (dt * sum (i - m)^2).
  const float m = 0.5f * static_cast<float>(n - 1);
  float denom = 0.0f;
  for (int i = 0; i < n; ++i) {
    const float di = static_cast<float>(i) - m;
    denom = denom + di * di;
  }
  for (int a = 0; a < 3; ++a) {
    float num = 0.0f;
    for (int i = 0; i < n; ++i) {
      const int idx = (s->history_head - (n - 1) + i + kVelocityWindow) % kVelocityWindow;
      num = num + (static_cast<float>(i) - m) * s->centre_history[idx][a];
    }
    velocity[a] = n > 1 ? num / (kObsDt * denom) : 0.0f;
  }
}

// Builds the observation for `layout` into obs[obs_layout_info(layout).dim], using (and for the
// rich layout, updating) `state`. fk receives the float kinematics for callers that need them.
inline void build_observation(ObsLayout layout, const RawInputs& in, ObsState* state, float* obs,
                              FkResult<float>* fk) {
  forward_kinematics(in.q, fk);
  const Vec3<float> ee = fk->frame[ur5e::kNumJoints].p;
  const Vec3<float> centre{in.obstacle_centre[0], in.obstacle_centre[1], in.obstacle_centre[2]};
  int k = 0;
  for (int j = 0; j < ur5e::kNumJoints; ++j) obs[k++] = in.q[j];
  obs[k++] = in.target[0] - ee.x;
  obs[k++] = in.target[1] - ee.y;
  obs[k++] = in.target[2] - ee.z;
  for (int p = 0; p < ur5e::kNumReferencePoints; ++p) {
    const Vec3<float> d = fk->points[p] - centre;
    obs[k++] = std::sqrt(norm_squared(d)) - in.obstacle_radius;  // IEEE sqrt: correctly rounded
  }
  obs[k++] = in.obstacle_radius;
  if (layout == ObsLayout::kPaper) return;
  obs[k++] = centre.x - ee.x;
  obs[k++] = centre.y - ee.y;
  obs[k++] = centre.z - ee.z;
  float velocity[3];
  obs_update_velocity(state, in.obstacle_centre, velocity);
  obs[k++] = velocity[0];
  obs[k++] = velocity[1];
  obs[k++] = velocity[2];
  for (int j = 0; j < kActionDim; ++j) obs[k++] = state->prev_action[j];
}

}  // namespace evade
EVADE_STRICT_FP_END
