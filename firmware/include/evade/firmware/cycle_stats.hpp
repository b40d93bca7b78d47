// Compute-time statistics of the control cycle, in HAL timer ticks (the port says what a tick
// is: CPU cycles on Cortex-M, nanoseconds on the host).
#pragma once

#include <cstdint>

namespace evade {
namespace firmware {

struct CycleStats {
  uint32_t cycles;       // cycles measured
  uint32_t last_ticks;   // the last cycle
  uint32_t max_ticks;    // the slowest cycle
  uint64_t total_ticks;  // sum over all cycles (mean = total / cycles)
};

inline void cycle_stats_reset(CycleStats* s) {
  s->cycles = 0;
  s->last_ticks = 0;
  s->max_ticks = 0;
  s->total_ticks = 0;
}

inline void cycle_stats_add(CycleStats* s, uint32_t ticks) {
  ++s->cycles;
  s->last_ticks = ticks;
  if (ticks > s->max_ticks) s->max_ticks = ticks;
  s->total_ticks += ticks;
}

// Mean ticks per cycle (0 before the first cycle).
inline uint32_t cycle_stats_mean(const CycleStats& s) {
  return s.cycles == 0 ? 0u : static_cast<uint32_t>(s.total_ticks / s.cycles);
}

}  // namespace firmware
}  // namespace evade
