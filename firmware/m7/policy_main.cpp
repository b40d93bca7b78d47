// The policy image for QEMU mps2-an500: one generated policy (EVADE_FIRMWARE_POLICY_NS, any
// arithmetic and panel width) alone, without the supervisor: its golden vectors (the reference
// evaluator's bits, computed on the host at generation time) and the instructions of one
// controller_step over the golden step sequence. CTest firmware_m7_policy_qemu builds one per
// variant (docs/firmware.md). Exit status 0 only if every golden value matched.
#include EVADE_FIRMWARE_POLICY_GOLDEN_HEADER

#include "board.hpp"
#include "semihosting.hpp"
#include "text.hpp"

namespace {

namespace policy = EVADE_FIRMWARE_POLICY_NS;

policy::State g_state;  // static: RAM is counted by the linker, not the stack

// 2,000,000 instructions (1,000,000 x subs + bne) timed by SysTick, as in check_main.cpp: under
// QEMU -icount shift=0 this gives instructions per tick.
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
  using evade::firmware::Text;
  evade::m7::systick_start();
  const uint32_t calibration = calibration_ticks();
  const policy::golden::CheckResult golden = policy::golden::check_all();
  // controller_step over the golden sequence from reset(), without its last (NaN) step, which
  // returns early.
  policy::reset(&g_state);
  uint32_t max_ticks = 0, total_ticks = 0;
  const int steps = policy::golden::kNumSteps - 1;
  for (int k = 0; k < steps; ++k) {
    const evade::RawInputs in = policy::golden::step_input(k);
    float qdot[policy::kActDim];
    const uint32_t start = evade::m7::systick_elapsed();
    policy::controller_step(in, &g_state, qdot);
    const uint32_t ticks = evade::m7::systick_elapsed() - start;
    max_ticks = ticks > max_ticks ? ticks : max_ticks;
    total_ticks += ticks;
  }
  print(Text()
            .str("policy: arithmetic ")
            .str(evade::policy_arithmetic_name(policy::kArithmetic))
            .str(" golden compared ")
            .dec(static_cast<uint32_t>(golden.compared))
            .str(" mismatches ")
            .dec(static_cast<uint32_t>(golden.mismatches)));
  print(Text()
            .str("policy_timing: controller_step steps ")
            .dec(static_cast<uint32_t>(steps))
            .str(" max_ticks ")
            .dec(max_ticks)
            .str(" mean_ticks ")
            .dec(total_ticks / static_cast<uint32_t>(steps))
            .str(" (SysTick)"));
  print(Text().str("calibration: 2000000 instructions ").dec(calibration).str(" ticks"));
  print(Text().str("stack: high water ").dec(evade::m7::stack_high_water()).str(" bytes"));
  evade::m7::semihost_exit(golden.compared > 0 && golden.mismatches == 0);
}
