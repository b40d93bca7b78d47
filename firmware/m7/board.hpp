// The board support the images need: SysTick as the cycle-statistics timer (core clock ticks),
// the stack high-water mark, and exit through semihosting.
#pragma once

#include <cstdint>

namespace evade {
namespace m7 {

void systick_start();         // free-running at the core clock, no interrupt
uint32_t systick_elapsed();   // core clock ticks since systick_start() (call < 2^24 ticks apart)
uint32_t stack_high_water();  // bytes of the stack region ever used (startup.S paints it)

}  // namespace m7
}  // namespace evade

extern "C" [[noreturn]] void board_exit();  // main returned: a failure
