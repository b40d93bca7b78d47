// The application image: what a board runs. SysTick interrupts every 10 ms; the main loop runs
// one controller cycle per tick through the board HAL. The HAL reads a mailbox that the sensor
// and communication drivers fill (not part of this example) and writes the command back to it.
// Built to report the application's flash, RAM and stack (docs/firmware.md). Built again with
// EVADE_FW_APP_SCRIPT, SysTick plays the drivers' part with a scripted input (app_script.hpp)
// and the image stops after it: run in QEMU by tests/firmware_m7_app_qemu.cmake.
#include <cstdint>

#include "board.hpp"
#include "evade/firmware/firmware.hpp"
#include "replay.hpp"  // recording_config(): the configuration the replay was recorded with
#ifdef EVADE_FW_APP_SCRIPT
#include "app_script.hpp"
#include "semihosting.hpp"
#endif

namespace {

using namespace evade::firmware;

constexpr uint32_t kCoreHz = 480000000u;  // e.g. STM32H7

// Filled by the drivers (DMA, interrupts); read once per cycle.
struct Mailbox {
  JointSample joints;
  float target[3];
  ObstacleSample obstacle;
  float command[evade::ur5e::kNumJoints];
};
volatile uint32_t g_now_us = 0;
volatile bool g_tick = false;
Mailbox g_mailbox;

volatile uint32_t& dwt_cyccnt() {
  return *reinterpret_cast<volatile uint32_t*>(0xE0001004u);
}

class BoardHal {
 public:
  uint32_t now_us() { return g_now_us; }
  uint32_t timer_ticks() { return dwt_cyccnt(); }  // core clock cycles
  void read_joints(JointSample* s) { *s = g_mailbox.joints; }
  void read_target(float target[3]) {
    for (int a = 0; a < 3; ++a) target[a] = g_mailbox.target[a];
  }
  void read_obstacle(ObstacleSample* s) { *s = g_mailbox.obstacle; }
  void write_command(const float qdot[evade::ur5e::kNumJoints]) {
    for (int j = 0; j < evade::ur5e::kNumJoints; ++j) g_mailbox.command[j] = qdot[j];
  }
};

FirmwareState g_state;  // trivial type: zero in .bss, no constructor to run

void start_timers() {
  *reinterpret_cast<volatile uint32_t*>(0xE000EDFCu) |= 1u << 24;            // DEMCR.TRCENA
  *reinterpret_cast<volatile uint32_t*>(0xE0001FB0u) = 0xC5ACCE55u;          // DWT lock access (M7)
  *reinterpret_cast<volatile uint32_t*>(0xE0001000u) |= 1u;                  // DWT_CTRL.CYCCNTENA
  *reinterpret_cast<volatile uint32_t*>(0xE000E014u) = kCoreHz / 100u - 1u;  // SysTick 100 Hz
  *reinterpret_cast<volatile uint32_t*>(0xE000E018u) = 0;
  *reinterpret_cast<volatile uint32_t*>(0xE000E010u) = 0x7u;  // ENABLE | TICKINT | core clock
}

}  // namespace

#ifdef EVADE_FW_APP_SCRIPT
namespace {
volatile int g_script_cycle = 0;  // read by SysTick: which scripted input comes next
uint64_t g_script_hash = evade::firmware::kFnvOffset;

// After each cycle: hash the command the HAL wrote; after the script, report and stop.
void script_after_cycle() {
  namespace script = evade::firmware::app_script;
  g_script_hash = script::hash_command(g_script_hash, g_mailbox.command);
  g_script_cycle = g_script_cycle + 1;
  if (g_script_cycle < script::kCycles) return;
  evade::m7::semihost_write(script::command_line(g_state.stats.cycles, g_script_hash).c_str());
  evade::m7::semihost_write("\n");
  evade::m7::semihost_exit(true);
}
}  // namespace
#endif

extern "C" void SysTick_Handler() {
  g_now_us = g_now_us + 10000u;
#ifdef EVADE_FW_APP_SCRIPT
  evade::firmware::app_script::inputs(g_script_cycle, g_now_us, &g_mailbox.joints, g_mailbox.target,
                                      &g_mailbox.obstacle);
#endif
  g_tick = true;
}

int main() {
  const FirmwareConfig config = recording_config();  // constant after start-up
  firmware_reset(config, &g_state);
  start_timers();
  BoardHal hal;
  for (;;) {
    while (!g_tick) asm volatile("wfi" ::: "memory");  // the mailbox may change
    g_tick = false;
    firmware_cycle(config, &g_state, hal);
#ifdef EVADE_FW_APP_SCRIPT
    script_after_cycle();
#endif
  }
}
