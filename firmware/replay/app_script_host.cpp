// evade-firmware-app-script: the application image's scripted QEMU run (app_script.hpp) on the
// host. A cycle at SysTick tick k + 1 reads script cycle k at now_us = (k + 1) x 10 ms, as the
// image does; prints the same "commands:" line.
#include <cstdio>
#include <memory>

#include "app_script.hpp"
#include "replay.hpp"

namespace {

using namespace evade::firmware;

class ScriptHal {
 public:
  int k = 0;
  uint64_t hash = kFnvOffset;
  uint32_t now_us() { return static_cast<uint32_t>(k + 1) * app_script::kPeriodUs; }
  uint32_t timer_ticks() { return 0; }
  void read_joints(JointSample* s) {
    float target[3];
    ObstacleSample o;
    app_script::inputs(k, now_us(), s, target, &o);
  }
  void read_target(float target[3]) {
    JointSample s;
    ObstacleSample o;
    app_script::inputs(k, now_us(), &s, target, &o);
  }
  void read_obstacle(ObstacleSample* o) {
    JointSample s;
    float target[3];
    app_script::inputs(k, now_us(), &s, target, o);
  }
  void write_command(const float qdot[evade::ur5e::kNumJoints]) {
    hash = app_script::hash_command(hash, qdot);
  }
};

}  // namespace

int main() {
  auto state = std::make_unique<FirmwareState>();
  const FirmwareConfig config = recording_config();
  firmware_reset(config, state.get());
  ScriptHal hal;
  for (; hal.k < app_script::kCycles; ++hal.k) firmware_cycle(config, state.get(), hal);
  std::printf("%s\n", app_script::command_line(state->stats.cycles, hal.hash).c_str());
  return 0;
}
