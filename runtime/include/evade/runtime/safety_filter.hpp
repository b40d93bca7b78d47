// Predictive safety filter (docs/safety_filter.md): between the policy's joint velocity command
// and the robot, it changes the command as little as possible so that, under a constant-velocity
// prediction of the observed obstacle and the robot's acceleration ramp, every collision
// capsule's clearance obeys a control barrier function (CBF) condition:
//   minimise sum_j (u_j - r_j)^2  subject to  g_k . u >= n_k . v_obs - gamma (h'_k - margin)
// over the velocities the robot can reach this cycle (r = the nominal command clipped to them).
//
// Steps, in this order every cycle:
//   1. a velocity model in the caller's state that is non-finite or beyond max_speed
//      (corrupt memory) is reset to zero                                              (state-reset)
//   2. joint angles non-finite or outside the UR5e limits, obstacle centre/radius
//      non-finite or implausible, nominal command missing, non-finite or beyond
//      max_speed: forget the obstacle history and ramp to a stop                    (stop)
//   3. fewer than recovery_cycles good cycles since a stop: ramp to a stop while
//      the velocity estimator refills                                                (recovering)
//   4. obstacle velocity: least-squares slope of the observed centres
//      (obs_update_velocity), its magnitude limited to max_obstacle_speed;
//      predicted centre c = observed + v_obs * prediction_time
//   5. per capsule k (moving links only): closest point p_k to c, clearance
//      h_k = |p_k - c| - r_k - r, normal n_k = (p_k - c) / |p_k - c|, g_k = J_k^T n_k;
//      h'_k = h_k + lag * (g_k . v - n_k . v_obs) (the clearance when the command
//      takes effect, v = the robot's velocity model); a constraint row if
//      h'_k < activation_distance
//   6. reachable box lo_j..hi_j = [v_j - max_accel dt, v_j + max_accel dt] within
//      +-max_speed; r = nominal clipped to it. If r satisfies every row, the output
//      is the nominal command, bit for bit                                           (pass)
//   7. otherwise `sweeps` sweeps of Hildreth's dual coordinate ascent over the rows
//      (duals in [0, max_dual]: soft constraints, an infeasible case gives the best
//      escape the box allows) with exact projection onto the box                    (acted)
//   8. non-finite output guard, velocity model update v <- the output clipped to
//      the box
// Heap-free, exception-free, float, fixed iteration counts; canonical arithmetic
// (docs/arithmetic.md: + - * / sqrt only). The output is finite for any input bits.
#pragma once

#include <cmath>  // std::sqrt only (IEEE: correctly rounded; vsqrt on the M7)
#include <cstdint>

#include "evade/runtime/geometry.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/observation.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr int kSafetyFilterMaxRows = ur5e::kNumCapsules;
constexpr int kSafetyFilterMaxSweeps = 64;

enum SafetyFilterFlag : uint32_t {
  kSfStateReset = 1u << 0,        // step 1
  kSfJointInvalid = 1u << 1,      // step 2
  kSfObstacleInvalid = 1u << 2,   // step 2
  kSfNominalInvalid = 1u << 3,    // step 2
  kSfRecovering = 1u << 4,        // step 3
  kSfObstacleSpeedCut = 1u << 5,  // step 4: the velocity estimate was limited
  kSfActive = 1u << 6,            // step 5: at least one constraint row
  kSfActed = 1u << 7,             // step 7: the command was changed
  kSfInfeasible = 1u << 8,        // step 7: a row still violated after the solve
  kSfStop = 1u << 9,              // steps 2-3: the output is a ramp to a stop
};
constexpr int kNumSafetyFilterFlags = 10;

inline const char* safety_filter_flag_name(int bit) {
  constexpr const char* kNames[kNumSafetyFilterFlags] = {"state-reset",      "joint-invalid",
                                                         "obstacle-invalid", "nominal-invalid",
                                                         "recovering",       "obstacle-speed-cut",
                                                         "active",           "acted",
                                                         "infeasible",       "stop"};
  return bit >= 0 && bit < kNumSafetyFilterFlags ? kNames[bit] : "unknown";
}

struct SafetyFilterConfig {
  float dt = 0.01f;                                            // [s] cycle period
  float max_speed = static_cast<float>(ur5e::kMaxJointSpeed);  // [rad/s]
  float max_accel = static_cast<float>(ur5e::kMaxJointAccel);  // [rad/s^2] the robot's ramp
  float activation_distance = 0.10f;      // [m] rows for capsules with h' below this
  float margin = 0.02f;                   // [m] clearance the barrier converges to
  float gamma = 20.0f;                    // [1/s] barrier rate
  float lag = 0.01f;                      // [s] h is predicted this far with the current velocity
  float prediction_time = 0.0f;           // [s] obstacle centre predicted this far ahead
  float max_dual = 100.0f;                // soft-constraint bound on each dual variable
  int sweeps = 20;                        // Hildreth sweeps (clamped to 1..kSafetyFilterMaxSweeps)
  int recovery_cycles = 3;                // good cycles after a stop before filtering resumes
  float max_obstacle_coordinate = 50.0f;  // [m] |centre_i| beyond this is implausible
  float max_obstacle_radius = 1.0f;       // [m] radius in [0, this]
  float max_obstacle_speed = 10.0f;       // [m/s] the velocity estimate is limited to this
  float nominal_speed_tolerance = 1e-4f;  // relative slack on |nominal| <= max_speed
};

// Caller-owned; safety_filter_reset() before the first cycle.
struct SafetyFilterState {
  float velocity[ur5e::kNumJoints];  // model of the robot's velocity (its ramped command) [rad/s]
  ObsState obs;                      // obstacle velocity estimator
  int good_cycles;                   // consecutive cycles without an input fault
};

inline void safety_filter_reset(SafetyFilterState* s, const SafetyFilterConfig& config) {
  for (int j = 0; j < ur5e::kNumJoints; ++j) s->velocity[j] = 0.0f;
  obs_state_reset(&s->obs);
  s->good_cycles = config.recovery_cycles;  // no fault before the first cycle
}

struct SafetyFilterInputs {
  RawInputs raw;              // joints, target (unused), observed obstacle
  const float* qdot_nominal;  // the policy's command [rad/s] (6), nullptr if none
};

struct SafetyFilterOutput {
  float qdot[ur5e::kNumJoints];  // the command to send [rad/s], always finite
  uint32_t flags;                // SafetyFilterFlag bits
  bool acted;                    // the command differs from the nominal one
  int active_constraints;        // constraint rows this cycle
  float min_clearance;           // [m] smallest h_k to the predicted centre (1e9 if not computed)
  float max_violation;           // [m/s] largest row violation after the solve (0 if none)
};

namespace safety_filter_detail {

inline bool finite(float x) {
  return x == x && x - x == 0.0f;
}

inline float clip(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// Rows a_i . u >= b_i (a_i in a[i][0..6)). The QP:
//   min 0.5 |u - r|^2 + max_dual sum_i max(0, b_i - a_i . u)  s.t.  lo <= u <= hi
// by Hildreth's dual coordinate ascent: u = clip(r + sum_i lambda_i a_i) (the box multipliers
// solved exactly after every row update), lambda_i in [0, max_dual]. Fixed `sweeps` sweeps over
// rows 0..n-1 in order. r must lie in the box. Returns the largest violation b_i - a_i . u (>= 0).
inline float solve_qp(int n, const float a[][ur5e::kNumJoints], const float* b, const float* r,
                      const float* lo, const float* hi, int sweeps, float max_dual,
                      float* u) noexcept {
  constexpr int kJ = ur5e::kNumJoints;
  float s[kJ];
  float lambda[kSafetyFilterMaxRows];
  float inv_norm2[kSafetyFilterMaxRows];
  for (int j = 0; j < kJ; ++j) {
    s[j] = r[j];
    u[j] = r[j];
  }
  for (int i = 0; i < n; ++i) {
    lambda[i] = 0.0f;
    float n2 = 0.0f;
    for (int j = 0; j < kJ; ++j) n2 = n2 + a[i][j] * a[i][j];
    inv_norm2[i] = 1.0f / (n2 + 1e-12f);
  }
  for (int it = 0; it < sweeps; ++it) {
    for (int i = 0; i < n; ++i) {
      float au = 0.0f;
      for (int j = 0; j < kJ; ++j) au = au + a[i][j] * u[j];
      const float next = clip(lambda[i] + (b[i] - au) * inv_norm2[i], 0.0f, max_dual);
      const float d = next - lambda[i];
      lambda[i] = next;
      for (int j = 0; j < kJ; ++j) {
        s[j] = s[j] + d * a[i][j];
        u[j] = clip(s[j], lo[j], hi[j]);
      }
    }
  }
  float worst = 0.0f;
  for (int i = 0; i < n; ++i) {
    float au = 0.0f;
    for (int j = 0; j < kJ; ++j) au = au + a[i][j] * u[j];
    const float v = b[i] - au;
    if (v > worst) worst = v;
  }
  return worst;
}

}  // namespace safety_filter_detail

// One cycle. Never fails; see the steps at the top of the file.
inline SafetyFilterOutput safety_filter_step(const SafetyFilterConfig& cfg, SafetyFilterState* st,
                                             const SafetyFilterInputs& in) {
  using safety_filter_detail::clip;
  using safety_filter_detail::finite;
  constexpr int kJ = ur5e::kNumJoints;
  SafetyFilterOutput out;
  out.flags = 0;
  out.acted = false;
  out.active_constraints = 0;
  out.min_clearance = 1e9f;
  out.max_violation = 0.0f;
  const float max_delta = cfg.max_accel * cfg.dt;

  // Step 1.
  for (int j = 0; j < kJ; ++j) {
    if (!(st->velocity[j] >= -cfg.max_speed && st->velocity[j] <= cfg.max_speed)) {
      for (int k = 0; k < kJ; ++k) st->velocity[k] = 0.0f;
      out.flags |= kSfStateReset;
      break;
    }
  }

  // Step 2.
  const RawInputs& raw = in.raw;
  for (int j = 0; j < kJ; ++j)
    if (!(raw.q[j] >= static_cast<float>(ur5e::kJointLower[j]) &&
          raw.q[j] <= static_cast<float>(ur5e::kJointUpper[j])))
      out.flags |= kSfJointInvalid;  // NaN fails both comparisons
  for (int a = 0; a < 3; ++a)
    if (!(raw.obstacle_centre[a] >= -cfg.max_obstacle_coordinate &&
          raw.obstacle_centre[a] <= cfg.max_obstacle_coordinate))
      out.flags |= kSfObstacleInvalid;
  if (!(raw.obstacle_radius >= 0.0f && raw.obstacle_radius <= cfg.max_obstacle_radius))
    out.flags |= kSfObstacleInvalid;
  const float limit = cfg.max_speed * (1.0f + cfg.nominal_speed_tolerance);
  if (!in.qdot_nominal) {
    out.flags |= kSfNominalInvalid;
  } else {
    for (int j = 0; j < kJ; ++j)
      if (!(in.qdot_nominal[j] >= -limit && in.qdot_nominal[j] <= limit))
        out.flags |= kSfNominalInvalid;
  }

  bool stop = false;
  if (out.flags & (kSfJointInvalid | kSfObstacleInvalid | kSfNominalInvalid)) {
    stop = true;
    st->good_cycles = 0;
    obs_state_reset(&st->obs);  // a slope across the fault would be wrong
  } else {
    // Step 4 (before step 3, so the estimator refills while recovering).
    float vo[3];
    obs_update_velocity(&st->obs, raw.obstacle_centre, vo);
    if (st->good_cycles < cfg.recovery_cycles) {  // Step 3.
      ++st->good_cycles;
      out.flags |= kSfRecovering;
      stop = true;
    } else {
      const float speed2 = (vo[0] * vo[0] + vo[1] * vo[1]) + vo[2] * vo[2];
      const float max2 = cfg.max_obstacle_speed * cfg.max_obstacle_speed;
      if (!(speed2 <= max2)) {
        const float scale = cfg.max_obstacle_speed / std::sqrt(speed2);
        for (int a = 0; a < 3; ++a) vo[a] = vo[a] * scale;
        out.flags |= kSfObstacleSpeedCut;
      }
      const Vec3<float> v_obs{vo[0], vo[1], vo[2]};
      const Vec3<float> c{raw.obstacle_centre[0] + vo[0] * cfg.prediction_time,
                          raw.obstacle_centre[1] + vo[1] * cfg.prediction_time,
                          raw.obstacle_centre[2] + vo[2] * cfg.prediction_time};

      // Step 5.
      Frame<float> frame[ur5e::kNumLinks];
      link_frames(raw.q, frame);
      float rows[kSafetyFilterMaxRows][kJ];
      float bounds[kSafetyFilterMaxRows];
      int n = 0;
      for (int k = 0; k < ur5e::kNumCapsules; ++k) {
        const ur5e::Capsule& cap = ur5e::kCapsules[k];
        if (cap.link == 0) continue;  // the base cannot move away
        const Segment<float> seg = capsule_segment(frame, k);
        const Vec3<float> ab = seg.b - seg.a;
        const float len2 = norm_squared(ab);
        float t = 0.0f;
        if (len2 > 0.0f) t = clamp01(dot(c - seg.a, ab) / len2);
        const Vec3<float> p = seg.a + t * ab;
        const Vec3<float> d = p - c;
        const float dist = std::sqrt(norm_squared(d));
        const float h = (dist - static_cast<float>(cap.radius)) - raw.obstacle_radius;
        if (h < out.min_clearance) out.min_clearance = h;
        // Centre on the axis: no direction is better than another, push up.
        const Vec3<float> nrm = dist > 1e-6f ? (1.0f / dist) * d : Vec3<float>{0.0f, 0.0f, 1.0f};
        float g[kJ];
        for (int j = 0; j < kJ; ++j) {
          g[j] = 0.0f;
          if (j < cap.link) g[j] = dot(nrm, cross(axis(frame[j], 2), p - frame[j].p));
        }
        float gv = 0.0f;
        for (int j = 0; j < kJ; ++j) gv = gv + g[j] * st->velocity[j];
        const float nv = dot(nrm, v_obs);
        const float h_lag = h + cfg.lag * (gv - nv);
        if (!(h_lag < cfg.activation_distance)) continue;
        for (int j = 0; j < kJ; ++j) rows[n][j] = g[j];
        bounds[n] = nv - cfg.gamma * (h_lag - cfg.margin);
        ++n;
      }
      out.active_constraints = n;
      if (n > 0) out.flags |= kSfActive;

      // Step 6.
      float lo[kJ], hi[kJ], r[kJ];
      for (int j = 0; j < kJ; ++j) {
        const float v = st->velocity[j];
        lo[j] = v - max_delta;
        hi[j] = v + max_delta;
        if (lo[j] < -cfg.max_speed) lo[j] = -cfg.max_speed;
        if (hi[j] > cfg.max_speed) hi[j] = cfg.max_speed;
        if (lo[j] > hi[j]) lo[j] = hi[j];  // only with a velocity model beyond max_speed
        r[j] = clip(in.qdot_nominal[j], lo[j], hi[j]);
      }
      bool violated = false;
      for (int i = 0; i < n; ++i) {
        float ar = 0.0f;
        for (int j = 0; j < kJ; ++j) ar = ar + rows[i][j] * r[j];
        violated = violated || ar < bounds[i];
      }
      for (int j = 0; j < kJ; ++j) out.qdot[j] = in.qdot_nominal[j];
      if (violated) {  // Step 7.
        const int sweeps =
            cfg.sweeps < 1
                ? 1
                : (cfg.sweeps > kSafetyFilterMaxSweeps ? kSafetyFilterMaxSweeps : cfg.sweeps);
        out.max_violation = safety_filter_detail::solve_qp(n, rows, bounds, r, lo, hi, sweeps,
                                                           cfg.max_dual, out.qdot);
        if (out.max_violation > 1e-3f) out.flags |= kSfInfeasible;
        out.flags |= kSfActed;
        out.acted = true;
      }
    }
  }

  if (stop) {  // a ramp to a stop from the velocity model
    out.flags |= kSfStop;
    out.acted = true;
    for (int j = 0; j < kJ; ++j) {
      const float v = st->velocity[j];
      out.qdot[j] = v - clip(v, -max_delta, max_delta);
    }
  }

  // Step 8.
  for (int j = 0; j < kJ; ++j) {
    if (!finite(out.qdot[j])) out.qdot[j] = 0.0f;  // unreachable with a finite config
    const float v = st->velocity[j];
    float next = clip(out.qdot[j], v - max_delta, v + max_delta);
    next = clip(next, -cfg.max_speed, cfg.max_speed);
    st->velocity[j] = finite(next) ? next : 0.0f;
  }
  return out;
}

}  // namespace evade
EVADE_STRICT_FP_END
