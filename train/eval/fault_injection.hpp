// FaultInjector: faults injected into the controller's inputs and the primary controller's
// command, so that `evade eval --faults KIND[:RATE[:CYCLES]][,...]` shows what the supervisor's
// fallback is for (docs/supervisor.md, "Fault injection"). Never part of the benchmark.
//
// Every fault comes in bursts: in each cycle outside a burst, a burst starts with probability
// RATE x dt (RATE bursts per second, default 1) and lasts CYCLES cycles (default 20 = 0.2 s).
// Kinds:
//   policy-nan       the primary's command is NaN on every joint
//   policy-range     the primary's command is out of range: each joint uniform in +-3 pi rad/s,
//                    joint 0 beyond +-1.5 pi
//   obstacle-stale   no obstacle measurement arrives: the last one, value and stamp, is seen
//                    again (the supervisor's watchdog can tell)
//   obstacle-frozen  the obstacle value is stuck but stamped fresh (a stuck tracker)
//   joints-stale     no joint reading arrives: the last one, values and stamp, is seen again
//   joints-frozen    joint readings stuck but stamped fresh (a stuck encoder)
// Draws come from the episode's own stream (NoiseStream::kFaults): episode k of seed s has the
// same faults whatever the thread count and the controller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "evade/runtime/observation.hpp"
#include "sim/rng.hpp"
#include "sim/task_sampler.hpp"

namespace evade {

enum class FaultKind : uint8_t {
  kPolicyNan,
  kPolicyRange,
  kObstacleStale,
  kObstacleFrozen,
  kJointsStale,
  kJointsFrozen,
};
constexpr int kNumFaultKinds = 6;
const char* fault_kind_name(FaultKind kind);

struct FaultSpec {
  FaultKind kind;
  double rate = 1.0;  // bursts per second (outside bursts)
  int cycles = 20;    // burst length [control cycles]
};

// Parses "KIND[:RATE[:CYCLES]][,...]"; throws std::invalid_argument naming the part and listing
// the valid kinds for bad input (unknown kind, RATE not in (0, 100], CYCLES not in [1, 1500]).
std::vector<FaultSpec> parse_faults(const std::string& text);

// The stamps a controller's clock sees for this cycle's inputs [us].
struct SensorStamps {
  uint32_t now_us;
  uint32_t joint_us;
  uint32_t obstacle_us;
};

class FaultInjector {
 public:
  explicit FaultInjector(std::vector<FaultSpec> faults);

  // Start of an episode: the episode's fault stream, no burst active.
  void reset(const EpisodeSpec& episode);
  // Start of a cycle: advances the bursts and applies the input faults to *in.
  void begin_cycle(RawInputs* in);
  // This cycle's stamps (fresh = now unless a stale fault holds them).
  const SensorStamps& stamps() const { return stamps_; }
  // Applies the command faults to the primary controller's command [rad/s].
  void corrupt_command(double qdot[ur5e::kNumJoints]);
  // Cycles of this episode in which each kind was active.
  const long long* active_cycles() const { return active_cycles_; }

 private:
  bool active(FaultKind kind) const { return remaining_[static_cast<int>(kind)] > 0; }

  std::vector<FaultSpec> faults_;
  Rng schedule_rng_{0}, value_rng_{0};
  uint32_t cycle_ = 0;
  SensorStamps stamps_ = {};
  int remaining_[kNumFaultKinds] = {};  // cycles left in each kind's burst
  RawInputs delivered_ = {};            // what the controller got last cycle
  long long active_cycles_[kNumFaultKinds] = {};
};

}  // namespace evade
