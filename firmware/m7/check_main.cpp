// The check image for QEMU mps2-an500: golden vectors and the recorded host episode through the
// whole controller (replay.hpp), results and hashes printed through semihosting. Exit status 0
// only if every golden value matched and the replay hash is the host's.
#include "board.hpp"
#include "replay.hpp"
#include "semihosting.hpp"

namespace evade {
namespace firmware {

uint32_t replay_timer_ticks() {
  return m7::systick_elapsed();
}

}  // namespace firmware
}  // namespace evade

namespace {

evade::firmware::FirmwareState g_state;  // static: RAM is counted by the linker, not the stack

// 2,000,000 instructions (1,000,000 x subs + bne) timed by SysTick: under QEMU -icount shift=0
// (1 ns per instruction) this gives instructions per tick, to turn ticks into instructions.
uint32_t calibration_ticks() {
  const uint32_t start = evade::m7::systick_elapsed();
  asm volatile(
      "ldr r0, =1000000\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n"
      :
      :
      : "r0", "cc");
  return evade::m7::systick_elapsed() - start;
}

void print(const evade::firmware::Text& t) {
  evade::m7::semihost_write(t.c_str());
  evade::m7::semihost_write("\n");
}

}  // namespace

int main() {
  using namespace evade::firmware;
  evade::m7::systick_start();
  const uint32_t calibration = calibration_ticks();
  const ReplayResult r = run_replay(&g_state);
  print(golden_line(r));
  print(replay_line(r));
  print(timing_line(r).str(" (SysTick)"));
  print(filter_line(r.filter));
  print(filter_timing_line(r.filter).str(" (SysTick)"));
  print(filter_line(r.planning, "planning: "));
  print(filter_timing_line(r.planning, "planning_timing: ").str(" (SysTick)"));
  print(Text().str("calibration: 2000000 instructions ").dec(calibration).str(" ticks"));
  print(Text().str("stack: high water ").dec(evade::m7::stack_high_water()).str(" bytes"));
  evade::m7::semihost_exit(replay_ok(r));
}
