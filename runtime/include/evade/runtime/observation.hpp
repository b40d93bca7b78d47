// The observation builder: raw inputs -> the policy's observation vector, in float.
//
// This is the one definition of every layout (observation_layout.hpp). The training environment,
// the reference evaluator and the generated inference code all call it, so the policy sees the
// same bits in training and on the robot. Heap-free; the caller owns ObsState.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>
#include <cstdint>

#include "evade/runtime/finite.hpp"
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
  // The obstacle measurement's stamps (benchmark v2, item 4): seconds from its capture to now
  // (>= 0; 0 under `ideal` perception) and 1 if it arrived since the previous cycle, else 0 (the
  // same measurement seen again). The paper and rich layouts ignore both; rich_stamped uses them.
  float obstacle_age;
  uint32_t obstacle_new;
};

// Obstacle velocity estimate: least-squares slope over the last kVelocityWindow observed centres
// (a fixed FIR filter). With 5 mm observation noise at 100 Hz its noise is ~0.08 m/s per axis
// and its lag (kVelocityWindow - 1) / 2 periods.
constexpr int kVelocityWindow = 8;
constexpr float kObsDt = 0.01f;

// rich_stamped: the fit uses the newest measurements (up to kVelocityWindow) captured within
// kStampedWindowSpan of the newest, and at least two: at 100 Hz the 8 of rich's window, at 30 Hz
// 4, at 15 Hz 2. The centre is extrapolated by at most kMaxExtrapolation: an older measurement
// is the supervisor's business (stale input), not the predictor's.
constexpr float kStampedWindowSpan = 0.1f;  // [s]
constexpr float kMaxExtrapolation = 0.15f;  // [s]

// Per-controller state the richer layouts need. Zero-initialise with obs_state_reset().
struct ObsState {
  float centre_history[kVelocityWindow][3];  // ring buffer of observed centres
  float capture_gap[kVelocityWindow];  // rich_stamped: newest entry's capture time - this one's [s]
  float newest_age;                    // rich_stamped: the newest entry's age last cycle [s]
  int history_len;                     // valid entries (saturates at the window)
  int history_head;                    // index of the newest entry
  float prev_action[kActionDim];       // last action in [-1, 1] (zero at start)
};

inline void obs_state_reset(ObsState* s) {
  for (int i = 0; i < kVelocityWindow; ++i) {
    s->centre_history[i][0] = s->centre_history[i][1] = s->centre_history[i][2] = 0.0f;
    s->capture_gap[i] = 0.0f;
  }
  s->newest_age = 0.0f;
  s->history_len = 0;
  s->history_head = kVelocityWindow - 1;
  for (int j = 0; j < kActionDim; ++j) s->prev_action[j] = 0.0f;
}

// Remembers the action the controller sent (call once per cycle, after the policy). A non-finite
// entry (the policy's answer to a non-finite input, which the supervisor or filter replaced) is
// remembered as 0, the value after reset: kept as NaN, it would make every later observation NaN
// and the policy would never recover from one bad sample.
inline void obs_state_record_action(ObsState* s, const float action[kActionDim]) {
  for (int j = 0; j < kActionDim; ++j) s->prev_action[j] = is_finite(action[j]) ? action[j] : 0.0f;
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

// rich_stamped: pushes the centre if the measurement arrived this cycle (or the history is empty),
// and returns the least-squares slope over the entries' capture times (zero for a single entry)
// and the newest centre extrapolated to now by its age. An age that is negative or not finite reads
// as 0 (no extrapolation; the supervisor judges stamps, not this estimator).
inline void obs_update_velocity_stamped(ObsState* s, const RawInputs& in, float velocity[3],
                                        float centre_now[3]) {
  const float age = in.obstacle_age >= 0.0f && in.obstacle_age < 1e30f ? in.obstacle_age : 0.0f;
  if (in.obstacle_new != 0u || s->history_len == 0) {
    // The previous newest is one cycle older now; this arrival was captured gap later. No heap,
    // no libm: a fixed ring in the caller's ObsState.
    const float gap = s->history_len == 0 ? 0.0f : (s->newest_age + kObsDt) - age;
    for (int i = 0; i < kVelocityWindow; ++i) s->capture_gap[i] = s->capture_gap[i] + gap;
    s->history_head = (s->history_head + 1) % kVelocityWindow;
    for (int a = 0; a < 3; ++a) s->centre_history[s->history_head][a] = in.obstacle_centre[a];
    s->capture_gap[s->history_head] = 0.0f;
    if (s->history_len < kVelocityWindow) ++s->history_len;
  }
  s->newest_age = age;
  int n = 1;
  while (n < s->history_len) {
    const int idx = (s->history_head - n + kVelocityWindow) % kVelocityWindow;
    if (n >= 2 && s->capture_gap[idx] > kStampedWindowSpan) break;
    ++n;
  }
  // Entry i (0 = newest) was captured at -gap_i; slope = sum (t_i - m) x_i / sum (t_i - m)^2.
  float m = 0.0f;
  for (int i = 0; i < n; ++i)
    m = m - s->capture_gap[(s->history_head - i + kVelocityWindow) % kVelocityWindow];
  m = m / static_cast<float>(n);
  float denom = 0.0f;
  for (int i = 0; i < n; ++i) {
    const float di = -s->capture_gap[(s->history_head - i + kVelocityWindow) % kVelocityWindow] - m;
    denom = denom + di * di;
  }
  const bool fit = n > 1 && denom > 0.0f;
  const float horizon = age > kMaxExtrapolation ? kMaxExtrapolation : age;
  for (int a = 0; a < 3; ++a) {
    float num = 0.0f;
    for (int i = 0; i < n; ++i) {
      const int idx = (s->history_head - i + kVelocityWindow) % kVelocityWindow;
      num = num + (-s->capture_gap[idx] - m) * s->centre_history[idx][a];
    }
    velocity[a] = fit ? num / denom : 0.0f;
    centre_now[a] = s->centre_history[s->history_head][a] + velocity[a] * horizon;
  }
}

// Builds the observation for `layout` into obs[obs_layout_info(layout).dim], using (and for the
// rich layout, updating) `state`. fk receives the float kinematics for callers that need them.
inline void build_observation(ObsLayout layout, const RawInputs& in, ObsState* state, float* obs,
                              FkResult<float>* fk) {
  forward_kinematics(in.q, fk);
  const Vec3<float> ee = fk->frame[ur5e::kNumJoints].p;
  float velocity[3];
  float stamped_centre[3];
  const bool stamped = layout == ObsLayout::kRichStamped;
  if (stamped) obs_update_velocity_stamped(state, in, velocity, stamped_centre);
  const float* c = stamped ? stamped_centre : in.obstacle_centre;
  const Vec3<float> centre{c[0], c[1], c[2]};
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
  if (!stamped) obs_update_velocity(state, in.obstacle_centre, velocity);
  obs[k++] = velocity[0];
  obs[k++] = velocity[1];
  obs[k++] = velocity[2];
  for (int j = 0; j < kActionDim; ++j) obs[k++] = state->prev_action[j];
}

}  // namespace evade
EVADE_STRICT_FP_END
