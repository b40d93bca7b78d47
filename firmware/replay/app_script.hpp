// The scripted HAL input of the application image's QEMU run (tests/firmware_m7_app_qemu.cmake):
// the recorded host episode (firmware_recording.hpp) played kPasses times in a row, its time
// stamps moved onto the application's clock with their ages kept. The Cortex-M7 image fills the
// mailbox with it from SysTick (app_main.cpp, EVADE_FW_APP_SCRIPT); the host
// (evade-firmware-app-script) feeds the same inputs to firmware_cycle. Both print command_line().
#pragma once

#include <cstdint>
#include <cstring>

#include "evade/firmware/firmware.hpp"
#include "evade/firmware/output_hash.hpp"
#include "firmware_recording.hpp"
#include "text.hpp"

namespace evade {
namespace firmware {
namespace app_script {

// Later passes start with a jump back to the episode's first pose: the stop paths run too.
constexpr int kPasses = 3;
constexpr int kCycles = kPasses * recording::kNumCycles;
constexpr uint32_t kPeriodUs = 10000;  // the application's SysTick period

// Inputs of script cycle k (0-based) read at application time now_us.
inline void inputs(int k, uint32_t now_us, JointSample* joints, float target[3],
                   ObstacleSample* obstacle) {
  const uint32_t* w = recording::kCycles[k % recording::kNumCycles];
  const uint32_t shift = now_us - w[recording::kNow];  // modulo 2^32, as the firmware's ages
  std::memcpy(joints->q, &w[recording::kJoints], sizeof joints->q);
  joints->stamp_us = w[recording::kJointStamp] + shift;
  std::memcpy(target, &w[recording::kTarget], 3 * sizeof(float));
  std::memcpy(obstacle->centre, &w[recording::kCentre], sizeof obstacle->centre);
  std::memcpy(&obstacle->radius, &w[recording::kRadius], sizeof obstacle->radius);
  obstacle->stamp_us = w[recording::kObstacleStamp] + shift;
}

inline uint64_t hash_command(uint64_t h, const float qdot[ur5e::kNumJoints]) {
  for (int j = 0; j < ur5e::kNumJoints; ++j) h = hash_float(h, qdot[j]);
  return h;
}

// "commands: cycles N hash H": FNV-1a of every command written, in order.
inline Text command_line(uint32_t cycles, uint64_t hash) {
  Text t;
  t.str("commands: cycles ").dec(cycles).str(" hash ").hex64(hash);
  return t;
}

}  // namespace app_script
}  // namespace firmware
}  // namespace evade
