// The controller application: one 100 Hz cycle reads the HAL, runs the generated policy
// (observation builder + network), optionally the predictive safety filter on its command, lets
// the safety supervisor choose policy / APF fallback / controlled stop and limit the command, and
// writes the joint velocity command.
//
// Like MuJoCo's mjModel/mjData: FirmwareConfig is the constant part (the supervisor's limits and
// the APF parameters), FirmwareState the small mutable part; the caller owns both (statically,
// on a microcontroller). No heap, no exceptions, no RTTI, no virtual calls.
#pragma once

#include <cstdint>

#include "evade/firmware/cycle_stats.hpp"
#include "evade/firmware/hal.hpp"
#include "evade/firmware/policy_binding.hpp"
#include "evade/runtime/safety_filter.hpp"
#include "evade/runtime/supervisor.hpp"

namespace evade {
namespace firmware {

// The predictive safety filter between the policy and the supervisor (docs/safety_filter.md).
// Off by default: then the cycle is exactly policy -> supervisor.
struct FirmwareFilterConfig {
  bool enabled = false;
  SafetyFilterConfig config;  // defaults = models/safety_filter.json
};

struct FirmwareConfig {
  SupervisorConfig supervisor;  // limits, watchdog, APF parameters (docs/supervisor.md)
  FirmwareFilterConfig filter;  // the safety filter, if enabled
};

// What one cycle decided; firmware_cycle() writes `qdot` to the HAL.
struct CycleOutput {
  float qdot[ur5e::kNumJoints];         // sent [rad/s]: finite, speed and acceleration limited
  float policy_qdot[ur5e::kNumJoints];  // the policy's proposal [rad/s] (NaN for bad inputs)
  SupervisorSource source;              // policy, apf or stop
  SupervisorReason reason;              // why (the deciding supervisor rule)
  uint32_t flags;                       // every supervisor rule that fired (SupervisorFlag)
  float clearance;                      // [m] robot-obstacle clearance (1e9 if not computed)
  // With the filter enabled: what the supervisor was given as the policy's command, and the
  // filter's flags (SafetyFilterFlag). Without it: filtered false, filter_qdot = policy_qdot.
  bool filtered;
  float filter_qdot[ur5e::kNumJoints];
  uint32_t filter_flags;
};

struct FirmwareState {
  policy::State policy;        // observation state, kinematics and scratch of the network
  SafetyFilterState filter;    // the filter's velocity model and obstacle estimator
  SupervisorState supervisor;  // previous command, APF velocity estimator, recovery counter
  CycleOutput last;            // the last cycle's decision and its reason
  CycleStats stats;            // compute time per cycle
  uint32_t source_count[kNumSupervisorSources];
  uint32_t reason_count[kNumSupervisorReasons];
  // The previous cycle's obstacle stamp: a measurement is new when its stamp changes.
  uint32_t obstacle_stamp_us;
  bool has_obstacle_stamp;
};

// Start (or restart) the controller: zero command, empty histories, counters cleared.
void firmware_reset(const FirmwareConfig& config, FirmwareState* state);

// The obstacle measurement's age [s] from its stamp (wrap-around arithmetic; a stamp from the
// future reads as a huge age, which the supervisor's rule 2 stops on), and whether it is new
// since the last cycle's stamp (`last_stamp_us`, if `has_last`). firmware_compute() uses it.
void obstacle_stamp_inputs(bool has_last, uint32_t last_stamp_us, uint32_t now_us,
                           uint32_t stamp_us, float* age, uint32_t* is_new);

// The cycle's computation on inputs already read; updates state->last and the counters.
const CycleOutput& firmware_compute(const FirmwareConfig& config, FirmwareState* state,
                                    const CycleInputs& in);

// One cycle through the HAL (hal.hpp lists the members a HAL needs). Times itself with the HAL's
// timer, from the first read to the command write, into state->stats.
template <class Hal>
const CycleOutput& firmware_cycle(const FirmwareConfig& config, FirmwareState* state, Hal& hal) {
  const uint32_t start = hal.timer_ticks();
  CycleInputs in;
  in.now_us = hal.now_us();
  hal.read_joints(&in.joints);
  hal.read_target(in.target);
  hal.read_obstacle(&in.obstacle);
  const CycleOutput& out = firmware_compute(config, state, in);
  hal.write_command(out.qdot);
  cycle_stats_add(&state->stats, hal.timer_ticks() - start);
  return out;
}

}  // namespace firmware
}  // namespace evade
