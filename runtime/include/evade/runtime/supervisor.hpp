// Safety supervisor: each 100 Hz cycle it chooses between the policy's command, the APF fallback
// and a controlled stop, by the rules of docs/supervisor.md, and limits whatever it sends.
//
// Rules, checked in this order every cycle (the first that fires decides the source; every rule
// that fires sets its flag):
//   1. joint angles non-finite or outside the UR5e limits           -> stop
//   2. stale inputs: joint timestamp older than max_input_age_us,
//      obstacle older than max_obstacle_age_us, or from the future   -> stop
//   3. target non-finite or outside the benchmark's boundary box     -> stop
//   4. obstacle centre/radius non-finite or implausible              -> stop
//   5. fewer than recovery_cycles good cycles since a stop by 1-4    -> stop
//   6. policy command missing, non-finite or beyond the speed limit  -> APF
//   7. robot-obstacle clearance below apf_clearance (if enabled)     -> APF (held apf_hold_cycles)
//   8. otherwise                                                     -> policy
//   9. the chosen APF command non-finite (cannot happen with valid
//      inputs and parameters; checked anyway)                        -> stop
// Then, whatever the source: |qdot_j| <= max_speed; and for the supervisor's own commands (APF,
// stop), |qdot_j - previous_j| <= max_accel * dt. The policy's command is not ramped unless
// ramp_policy is set: the robot's velocity interface (UR's speedj, the benchmark's servo) ramps
// it already, and a second ramp would change every nominal cycle (no rule fired, nothing to do).
// A stop is a ramp to zero at the acceleration limit. The output is finite whatever the inputs
// (non-finite state is reset). Heap-free, exception-free, float; the caller owns the state.
#pragma once

#include <cstdint>

#include "evade/runtime/apf.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/finite.hpp"
#include "evade/runtime/observation.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

enum class SupervisorSource : uint8_t { kPolicy = 0, kApf = 1, kStop = 2 };
constexpr int kNumSupervisorSources = 3;

// Why the source was chosen (the deciding rule).
enum class SupervisorReason : uint8_t {
  kNominal = 0,       // policy: every check passed
  kJointsInvalid,     // rule 1
  kInputStale,        // rule 2
  kTargetInvalid,     // rule 3
  kObstacleInvalid,   // rule 4
  kRecovering,        // rule 5
  kPolicyMissing,     // rule 6
  kPolicyNonFinite,   // rule 6
  kPolicyOutOfRange,  // rule 6
  kClearanceLow,      // rule 7
  kClearanceHold,     // rule 7, hysteresis
  kApfInvalid,        // rule 9
};
constexpr int kNumSupervisorReasons = 12;

// Every rule that fired this cycle, and the output limiters that acted.
enum SupervisorFlag : uint32_t {
  kSupJointNonFinite = 1u << 0,
  kSupJointOutOfRange = 1u << 1,
  kSupJointStale = 1u << 2,
  kSupObstacleStale = 1u << 3,
  kSupTargetNonFinite = 1u << 4,
  kSupTargetOutOfRange = 1u << 5,
  kSupObstacleNonFinite = 1u << 6,
  kSupObstacleOutOfRange = 1u << 7,
  kSupRecovering = 1u << 8,
  kSupPolicyMissing = 1u << 9,
  kSupPolicyNonFinite = 1u << 10,
  kSupPolicyOutOfRange = 1u << 11,
  kSupClearanceLow = 1u << 12,
  kSupApfNonFinite = 1u << 13,
  kSupSpeedLimited = 1u << 14,
  kSupAccelLimited = 1u << 15,
  kSupStateReset = 1u << 16,  // the caller's state held non-finite values and was reset
};
constexpr int kNumSupervisorFlags = 17;

inline const char* supervisor_source_name(SupervisorSource s) {
  switch (s) {
    case SupervisorSource::kPolicy:
      return "policy";
    case SupervisorSource::kApf:
      return "apf";
    case SupervisorSource::kStop:
      return "stop";
  }
  return "unknown";
}

inline const char* supervisor_reason_name(SupervisorReason r) {
  switch (r) {
    case SupervisorReason::kNominal:
      return "nominal";
    case SupervisorReason::kJointsInvalid:
      return "joints-invalid";
    case SupervisorReason::kInputStale:
      return "input-stale";
    case SupervisorReason::kTargetInvalid:
      return "target-invalid";
    case SupervisorReason::kObstacleInvalid:
      return "obstacle-invalid";
    case SupervisorReason::kRecovering:
      return "recovering";
    case SupervisorReason::kPolicyMissing:
      return "policy-missing";
    case SupervisorReason::kPolicyNonFinite:
      return "policy-non-finite";
    case SupervisorReason::kPolicyOutOfRange:
      return "policy-out-of-range";
    case SupervisorReason::kClearanceLow:
      return "clearance-low";
    case SupervisorReason::kClearanceHold:
      return "clearance-hold";
    case SupervisorReason::kApfInvalid:
      return "apf-invalid";
  }
  return "unknown";
}

// Flag bit i's name (i = 0 .. kNumSupervisorFlags - 1).
inline const char* supervisor_flag_name(int bit) {
  constexpr const char* kNames[kNumSupervisorFlags] = {
      "joint-non-finite",  "joint-out-of-range",  "joint-stale",         "obstacle-stale",
      "target-non-finite", "target-out-of-range", "obstacle-non-finite", "obstacle-out-of-range",
      "recovering",        "policy-missing",      "policy-non-finite",   "policy-out-of-range",
      "clearance-low",     "apf-non-finite",      "speed-limited",       "accel-limited",
      "state-reset"};
  return bit >= 0 && bit < kNumSupervisorFlags ? kNames[bit] : "unknown";
}

struct SupervisorConfig {
  ApfParams<float> apf;  // the fallback's parameters (must be admissible)
  float dt = 0.01f;      // [s] cycle period
  float max_speed = static_cast<float>(ur5e::kMaxJointSpeed);  // [rad/s]
  float max_accel = static_cast<float>(ur5e::kMaxJointAccel);  // [rad/s^2]
  uint32_t max_input_age_us = 30000;                           // joints' watchdog: 3 cycles
  // The obstacle measurement's watchdog: its perception latency plus a few measurement periods
  // (evade eval derives it from --perception; 30 ms fits ideal perception's 100 Hz, no delay).
  uint32_t max_obstacle_age_us = 30000;
  float joint_margin = 0.0f;              // [rad] inside the UR5e limits
  float max_obstacle_coordinate = 50.0f;  // [m] |centre_i| beyond this is implausible
  float max_obstacle_radius = 1.0f;       // [m] radius in [0, this]
  float policy_speed_tolerance = 1e-4f;   // relative slack on |policy qdot| <= max_speed
  float apf_clearance = -1.0f;            // [m] APF below this clearance; < 0 disables rule 7
  int apf_hold_cycles = 10;               // rule 7 keeps the APF this many cycles after
  int recovery_cycles = 5;                // good cycles needed after a stop by rules 1-4
  // Also ramp the policy's command at max_accel: for a robot whose velocity interface does not
  // limit acceleration itself. Off: a nominal cycle passes the policy's command unchanged.
  bool ramp_policy = false;
};

// Caller-owned state; supervisor_reset() before the first cycle.
struct SupervisorState {
  float prev_qdot[ur5e::kNumJoints];  // last output [rad/s]
  ObsState obs;                       // the APF's obstacle velocity estimator
  int good_cycles;                    // consecutive cycles without an input fault
  int hold;                           // remaining APF hold cycles (rule 7)
};

inline void supervisor_reset(SupervisorState* s, const SupervisorConfig& config) {
  for (int j = 0; j < ur5e::kNumJoints; ++j) s->prev_qdot[j] = 0.0f;
  obs_state_reset(&s->obs);
  s->good_cycles = config.recovery_cycles;  // no fault before the first cycle
  s->hold = 0;
}

struct SupervisorInputs {
  RawInputs raw;               // joints, target, obstacle (observed)
  uint32_t now_us;             // the supervisor's clock this cycle
  uint32_t joint_stamp_us;     // when the joint angles were measured
  uint32_t obstacle_stamp_us;  // when the obstacle was observed
  const float* policy_qdot;    // the policy's command [rad/s] (6), nullptr if none this cycle
};

struct SupervisorOutput {
  float qdot[ur5e::kNumJoints];  // the command to send [rad/s], always finite and limited
  SupervisorSource source;
  SupervisorReason reason;
  uint32_t flags;   // SupervisorFlag bits
  float clearance;  // [m] robot-obstacle capsule clearance (1e9 if not computed)
};

namespace supervisor_detail {

inline bool finite(float x) {
  return is_finite(x);
}  // false for NaN and +-Inf

// now - stamp in wrap-around uint32 arithmetic; a stamp from the future reads as a huge age.
inline bool stale(uint32_t now, uint32_t stamp, uint32_t max_age) {
  return now - stamp > max_age;
}

}  // namespace supervisor_detail

// One cycle. Never fails; see the rules at the top of the file.
inline SupervisorOutput supervisor_step(const SupervisorConfig& cfg, SupervisorState* st,
                                        const SupervisorInputs& in) {
  using supervisor_detail::finite;
  constexpr int kJ = ur5e::kNumJoints;
  SupervisorOutput out;
  out.flags = 0;
  out.clearance = 1e9f;
  for (int j = 0; j < kJ; ++j) {
    if (!finite(st->prev_qdot[j])) {
      for (int k = 0; k < kJ; ++k) st->prev_qdot[k] = 0.0f;
      out.flags |= kSupStateReset;
      break;
    }
  }
  const RawInputs& raw = in.raw;

  // Rules 1-4: the inputs.
  for (int j = 0; j < kJ; ++j) {
    if (!finite(raw.q[j])) {
      out.flags |= kSupJointNonFinite;
    } else if (raw.q[j] < static_cast<float>(ur5e::kJointLower[j]) + cfg.joint_margin ||
               raw.q[j] > static_cast<float>(ur5e::kJointUpper[j]) - cfg.joint_margin) {
      out.flags |= kSupJointOutOfRange;
    }
  }
  if (supervisor_detail::stale(in.now_us, in.joint_stamp_us, cfg.max_input_age_us))
    out.flags |= kSupJointStale;
  if (supervisor_detail::stale(in.now_us, in.obstacle_stamp_us, cfg.max_obstacle_age_us))
    out.flags |= kSupObstacleStale;
  for (int a = 0; a < 3; ++a) {
    if (!finite(raw.target[a])) {
      out.flags |= kSupTargetNonFinite;
    } else if (raw.target[a] < static_cast<float>(spec::kBoundaryLo[a]) ||
               raw.target[a] > static_cast<float>(spec::kBoundaryHi[a])) {
      out.flags |= kSupTargetOutOfRange;
    }
    if (!finite(raw.obstacle_centre[a])) {
      out.flags |= kSupObstacleNonFinite;
    } else if (!(raw.obstacle_centre[a] >= -cfg.max_obstacle_coordinate &&
                 raw.obstacle_centre[a] <= cfg.max_obstacle_coordinate)) {
      out.flags |= kSupObstacleOutOfRange;
    }
  }
  if (!finite(raw.obstacle_radius)) {
    out.flags |= kSupObstacleNonFinite;
  } else if (!(raw.obstacle_radius >= 0.0f && raw.obstacle_radius <= cfg.max_obstacle_radius)) {
    out.flags |= kSupObstacleOutOfRange;
  }

  SupervisorReason reason = SupervisorReason::kNominal;
  if (out.flags & (kSupJointNonFinite | kSupJointOutOfRange)) {
    reason = SupervisorReason::kJointsInvalid;
  } else if (out.flags & (kSupJointStale | kSupObstacleStale)) {
    reason = SupervisorReason::kInputStale;
  } else if (out.flags & (kSupTargetNonFinite | kSupTargetOutOfRange)) {
    reason = SupervisorReason::kTargetInvalid;
  } else if (out.flags & (kSupObstacleNonFinite | kSupObstacleOutOfRange)) {
    reason = SupervisorReason::kObstacleInvalid;
  }

  float cmd[kJ] = {0, 0, 0, 0, 0, 0};
  SupervisorSource source = SupervisorSource::kStop;
  if (reason != SupervisorReason::kNominal) {
    // A fault: stop, forget the velocity history (it would span the gap) and the hold.
    st->good_cycles = 0;
    st->hold = 0;
    obs_state_reset(&st->obs);
  } else {
    float velocity[3];
    obs_update_velocity(&st->obs, raw.obstacle_centre, velocity);
    if (st->good_cycles < cfg.recovery_cycles) {
      ++st->good_cycles;
      out.flags |= kSupRecovering;
      reason = SupervisorReason::kRecovering;
    } else {
      // Rule 6: the policy's command.
      if (!in.policy_qdot) {
        out.flags |= kSupPolicyMissing;
        reason = SupervisorReason::kPolicyMissing;
      } else {
        bool non_finite = false, out_of_range = false;
        const float limit = cfg.max_speed * (1.0f + cfg.policy_speed_tolerance);
        for (int j = 0; j < kJ; ++j) {
          const float v = in.policy_qdot[j];
          if (!finite(v)) {
            non_finite = true;
          } else if (v > limit || v < -limit) {
            out_of_range = true;
          }
        }
        if (non_finite) {
          out.flags |= kSupPolicyNonFinite;
          reason = SupervisorReason::kPolicyNonFinite;
        } else if (out_of_range) {
          out.flags |= kSupPolicyOutOfRange;
          reason = SupervisorReason::kPolicyOutOfRange;
        }
      }
      // Rule 7: clearance (computed only when enabled; it costs the capsule distances).
      if (cfg.apf_clearance >= 0.0f) {
        Frame<float> frame[ur5e::kNumLinks];
        link_frames(raw.q, frame);
        Segment<float> seg[ur5e::kNumCapsules];
        capsule_segments(frame, seg);
        const Vec3<float> c{raw.obstacle_centre[0], raw.obstacle_centre[1], raw.obstacle_centre[2]};
        out.clearance = obstacle_clearance(seg, c, raw.obstacle_radius);
        if (out.clearance < cfg.apf_clearance) {
          out.flags |= kSupClearanceLow;
          st->hold = cfg.apf_hold_cycles;
          if (reason == SupervisorReason::kNominal) reason = SupervisorReason::kClearanceLow;
        } else if (st->hold > 0) {
          --st->hold;
          if (reason == SupervisorReason::kNominal) reason = SupervisorReason::kClearanceHold;
        }
      }
      if (reason == SupervisorReason::kNominal) {
        source = SupervisorSource::kPolicy;
        for (int j = 0; j < kJ; ++j) cmd[j] = in.policy_qdot[j];
      } else {
        source = SupervisorSource::kApf;
        apf_joint_velocity(cfg.apf, raw.q, raw.target, raw.obstacle_centre, raw.obstacle_radius,
                           velocity, cmd);
        bool ok = true;
        for (int j = 0; j < kJ; ++j) ok = ok && finite(cmd[j]);
        if (!ok) {  // Rule 9.
          out.flags |= kSupApfNonFinite;
          reason = SupervisorReason::kApfInvalid;
          source = SupervisorSource::kStop;
          for (int j = 0; j < kJ; ++j) cmd[j] = 0.0f;
        }
      }
    }
  }

  // Limits on whatever goes out; a stop is the zero command through the same ramp.
  const bool ramp = source != SupervisorSource::kPolicy || cfg.ramp_policy;
  const float max_delta = cfg.max_accel * cfg.dt;
  for (int j = 0; j < kJ; ++j) {
    float v = cmd[j];
    if (v > cfg.max_speed) {
      v = cfg.max_speed;
      out.flags |= kSupSpeedLimited;
    } else if (v < -cfg.max_speed) {
      v = -cfg.max_speed;
      out.flags |= kSupSpeedLimited;
    }
    const float prev = st->prev_qdot[j];
    if (!ramp) {
      // The robot's own ramp limits the policy's command (see ramp_policy).
    } else if (v > prev + max_delta) {
      v = prev + max_delta;
      out.flags |= kSupAccelLimited;
    } else if (v < prev - max_delta) {
      v = prev - max_delta;
      out.flags |= kSupAccelLimited;
    }
    if (!finite(v)) v = 0.0f;  // unreachable with a finite config; the guarantee is unconditional
    out.qdot[j] = v;
    st->prev_qdot[j] = v;
  }
  out.source = source;
  out.reason = reason;
  return out;
}

}  // namespace evade
EVADE_STRICT_FP_END
