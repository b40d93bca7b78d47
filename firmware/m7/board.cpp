#include "board.hpp"

#include "semihosting.hpp"

extern "C" uint32_t _sstack[], _estack[];  // linker script

namespace evade {
namespace m7 {

namespace {

// SysTick registers (ARMv7-M architecture reference manual, B3.3).
volatile uint32_t& syst_csr() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E010u);
}
volatile uint32_t& syst_rvr() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E014u);
}
volatile uint32_t& syst_cvr() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E018u);
}

uint32_t last_value = 0;  // SysTick counts down from 0xFFFFFF
uint32_t elapsed = 0;

}  // namespace

void systick_start() {
  syst_rvr() = 0x00FFFFFFu;
  syst_cvr() = 0;
  syst_csr() = 0x5u;  // ENABLE | CLKSOURCE = processor clock, no interrupt
  last_value = syst_cvr();
  elapsed = 0;
}

uint32_t systick_elapsed() {
  const uint32_t now = syst_cvr();
  elapsed += (last_value - now) & 0x00FFFFFFu;
  last_value = now;
  return elapsed;
}

uint32_t stack_high_water() {
  const uint32_t* p = _sstack;
  while (p < _estack && *p == 0x5AC35AC3u) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(_estack) -
                               reinterpret_cast<uintptr_t>(p));
}

}  // namespace m7
}  // namespace evade

extern "C" void board_exit() {
  evade::m7::semihost_write("board: main returned\n");
  evade::m7::semihost_exit(false);
}

// Any fault or unexpected exception: report and stop with a failure status.
extern "C" void Fault_Handler() {
  evade::m7::semihost_write("board: fault\n");
  evade::m7::semihost_exit(false);
}

extern "C" __attribute__((weak)) void SysTick_Handler() {}
