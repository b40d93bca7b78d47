// evade-firmware-replay: the on-target checks (replay.hpp) run on the host. Prints the same
// golden, replay and filter lines as the Cortex-M7 image; exit 0 only if every output matched.
#include <chrono>
#include <cstdio>
#include <memory>

#include "replay.hpp"

namespace evade {
namespace firmware {

uint32_t replay_timer_ticks() {
  return static_cast<uint32_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count());
}

}  // namespace firmware
}  // namespace evade

int main() {
  using namespace evade::firmware;
  auto state = std::make_unique<FirmwareState>();
  const ReplayResult r = run_replay(state.get());
  std::printf("%s\n%s\n%s (ns)\n%s\n%s (ns)\n%s\n%s (ns)\n", golden_line(r).c_str(),
              replay_line(r).c_str(), timing_line(r).c_str(), filter_line(r.filter).c_str(),
              filter_timing_line(r.filter).c_str(), filter_line(r.planning, "planning: ").c_str(),
              filter_timing_line(r.planning, "planning_timing: ").c_str());
  return replay_ok(r) ? 0 : 1;
}
