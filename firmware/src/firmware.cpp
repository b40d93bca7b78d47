// Bit-exact path (docs/arithmetic.md): no contraction anywhere in this file, before any include.
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "evade/firmware/firmware.hpp"

namespace evade {
namespace firmware {

namespace {

// Rules 1-4 of the supervisor: the inputs themselves are bad (not the policy).
bool is_input_fault(SupervisorReason r) {
  return r == SupervisorReason::kJointsInvalid || r == SupervisorReason::kInputStale ||
         r == SupervisorReason::kTargetInvalid || r == SupervisorReason::kObstacleInvalid;
}

}  // namespace

void firmware_reset(const FirmwareConfig& config, FirmwareState* state) {
  policy::reset(&state->policy);
  safety_filter_reset(&state->filter, config.filter.config);
  supervisor_reset(&state->supervisor, config.supervisor);
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    state->last.qdot[j] = state->last.policy_qdot[j] = state->last.filter_qdot[j] = 0;
  state->last.filtered = config.filter.enabled;
  state->last.filter_flags = 0;
  state->last.source = SupervisorSource::kStop;
  state->last.reason = SupervisorReason::kNominal;
  state->last.flags = 0;
  state->last.clearance = 1e9f;
  cycle_stats_reset(&state->stats);
  for (uint32_t& c : state->source_count) c = 0;
  for (uint32_t& c : state->reason_count) c = 0;
  state->obstacle_stamp_us = 0;
  state->has_obstacle_stamp = false;
}

void obstacle_stamp_inputs(bool has_last, uint32_t last_stamp_us, uint32_t now_us,
                           uint32_t stamp_us, float* age, uint32_t* is_new) {
  *age = static_cast<float>(now_us - stamp_us) * 1e-6f;
  *is_new = !has_last || stamp_us != last_stamp_us ? 1u : 0u;
}

const CycleOutput& firmware_compute(const FirmwareConfig& config, FirmwareState* state,
                                    const CycleInputs& in) {
  RawInputs raw{};
  for (int j = 0; j < ur5e::kNumJoints; ++j) raw.q[j] = in.joints.q[j];
  for (int a = 0; a < 3; ++a) {
    raw.target[a] = in.target[a];
    raw.obstacle_centre[a] = in.obstacle.centre[a];
  }
  raw.obstacle_radius = in.obstacle.radius;
  obstacle_stamp_inputs(state->has_obstacle_stamp, state->obstacle_stamp_us, in.now_us,
                        in.obstacle.stamp_us, &raw.obstacle_age, &raw.obstacle_new);
  state->obstacle_stamp_us = in.obstacle.stamp_us;
  state->has_obstacle_stamp = true;

  // The policy runs every cycle, as in training (constant cycle time; a NaN input gives NaN
  // actions, which the supervisor refuses).
  CycleOutput& out = state->last;
  policy::controller_step(raw, &state->policy, out.policy_qdot);

  // The safety filter (if enabled) changes the policy's command as little as keeps the arm clear
  // of the predicted obstacle; the supervisor then treats its output as the policy's proposal.
  // Same order as `evade eval --controller supervised:policy+filter:MODEL,APF`.
  out.filtered = config.filter.enabled;
  out.filter_flags = 0;
  if (config.filter.enabled) {
    SafetyFilterInputs fi;
    fi.raw = raw;
    fi.qdot_nominal = out.policy_qdot;
    const SafetyFilterOutput f = safety_filter_step(config.filter.config, &state->filter, fi);
    for (int j = 0; j < ur5e::kNumJoints; ++j) out.filter_qdot[j] = f.qdot[j];
    out.filter_flags = f.flags;
  } else {
    for (int j = 0; j < ur5e::kNumJoints; ++j) out.filter_qdot[j] = out.policy_qdot[j];
  }

  SupervisorInputs si;
  si.raw = raw;
  si.now_us = in.now_us;
  si.joint_stamp_us = in.joints.stamp_us;
  si.obstacle_stamp_us = in.obstacle.stamp_us;
  si.policy_qdot = out.filter_qdot;
  const SupervisorOutput sup = supervisor_step(config.supervisor, &state->supervisor, si);

  for (int j = 0; j < ur5e::kNumJoints; ++j) out.qdot[j] = sup.qdot[j];
  out.source = sup.source;
  out.reason = sup.reason;
  out.flags = sup.flags;
  out.clearance = sup.clearance;
  ++state->source_count[static_cast<int>(sup.source)];
  ++state->reason_count[static_cast<int>(sup.reason)];

  // After bad inputs the policy's history (velocity window, previous action: NaN after a NaN
  // input) would poison later cycles; start it afresh, as the supervisor does its own. The
  // supervisor's recovery cycles refill it before the policy is trusted again.
  if (is_input_fault(sup.reason)) policy::reset(&state->policy);
  return out;
}

}  // namespace firmware
}  // namespace evade
