// The on-target checks, also built for the host: (a) the generated policy's golden vectors,
// (b) a recorded sequence of raw HAL inputs from a host episode through the whole controller
// cycle, (c) the same sequence with the safety filter enabled (FirmwareConfig::filter, its
// default parameters = models/safety_filter.json), (d) the same in the filter's planning mode
// (planner 1 = models/safety_filter_planning.json). Each prints one line with the hash of every
// output; host and target must print the same lines (tests/firmware_m7_qemu.cmake compares them).
#pragma once

#include <cstdint>

#include "evade/firmware/firmware.hpp"
#include "text.hpp"

namespace evade {
namespace firmware {

// One pass of the recording with the safety filter: cycles where it changed the command (not a
// stop), stopped, the supervisor's sources, the hash of every CycleOutput, and the time of the
// whole cycle and of the filter alone.
struct FilterPass {
  uint32_t cycles, acted, stop;
  uint32_t source_count[kNumSupervisorSources];
  uint64_t hash;
  uint32_t cycle_max_ticks, cycle_mean_ticks;
  uint32_t filter_max_ticks, filter_mean_ticks;  // safety_filter_step alone
  uint32_t mismatches;  // the filter again on the same inputs gave other flags (must be 0)
};

struct ReplayResult {
  uint32_t golden_compared, golden_mismatches;
  uint64_t golden_hash;  // every golden action and command, in order
  uint32_t cycles;
  uint32_t source_count[kNumSupervisorSources];
  uint64_t replay_hash;    // every CycleOutput of the recording, in order
  uint64_t expected_hash;  // what the host SIL computed when it recorded the episode
  // The recording was made with this policy (content hash and arithmetic), so expected_hash
  // applies; with another (the Cortex-M4F's int8 policy) only host and target are compared.
  bool recorded_policy;
  uint32_t max_ticks, mean_ticks;  // compute time per cycle, replay_timer_ticks() units
  FilterPass filter;               // (c) the projection (models/safety_filter.json)
  FilterPass planning;             // (d) the planning mode (planner 1)
};

// The port's timer for the cycle statistics (defined by each main: SysTick on the target).
uint32_t replay_timer_ticks();

// The firmware configuration the recording was made with (APF parameters, clearance rule).
FirmwareConfig recording_config();

// The safety filter parameters of the planning pass (d): models/safety_filter_planning.json's,
// written into the recording header at build time (evade-firmware-record --planning-filter).
SafetyFilterConfig planning_filter_config();

// Runs both checks. `state` is the caller's (static on the target).
ReplayResult run_replay(FirmwareState* state);

// True if every golden value matched and, for the recorded policy, the replay hash is the
// recorded one.
bool replay_ok(const ReplayResult& r);
// "golden: compared N mismatches N hash H"
Text golden_line(const ReplayResult& r);
// "replay: cycles N policy N apf N stop N hash H expected H" ("expected other-policy" if the
// recording was made with another policy)
Text replay_line(const ReplayResult& r);
// "timing: max_ticks N mean_ticks N" (not compared: it depends on the machine)
Text timing_line(const ReplayResult& r);
// "filter: cycles N acted N stop N policy N apf N stop N hash H" (prefix "planning: " for (d))
Text filter_line(const FilterPass& p, const char* prefix = "filter: ");
// "filter_timing: cycle max_ticks N mean_ticks N filter max_ticks N mean_ticks N" (not compared;
// prefix "planning_timing: " for (d))
Text filter_timing_line(const FilterPass& p, const char* prefix = "filter_timing: ");

}  // namespace firmware
}  // namespace evade
