// The RTDE HAL (firmware/include/evade/firmware/hal.hpp): the firmware's inputs from the newest
// RTDE state package (joint angles, stamped when it arrived) and the newest perception packet
// (stamped at its capture time, mapped into the control clock), the target, and the command
// kept for the next input package. The run loop (ur_run.cpp) fills it before each
// firmware_cycle(); like SilHal it owns no I/O, so every cycle's inputs are on record.
#pragma once

#include <time.h>

#include <cstdint>

#include "evade/firmware/hal.hpp"

namespace evade {
namespace ur {

class RtdeHal {
 public:
  void set_clock(uint32_t now_us) { now_us_ = now_us; }
  void set_joints(const double q[ur5e::kNumJoints], uint32_t stamp_us) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) joints_.q[j] = static_cast<float>(q[j]);
    joints_.stamp_us = stamp_us;
  }
  void set_target(const double target[3]) {
    for (int a = 0; a < 3; ++a) target_[a] = static_cast<float>(target[a]);
  }
  void set_obstacle(const double centre[3], double radius, uint32_t stamp_us) {
    for (int a = 0; a < 3; ++a) obstacle_.centre[a] = static_cast<float>(centre[a]);
    obstacle_.radius = static_cast<float>(radius);
    obstacle_.stamp_us = stamp_us;
  }

  uint32_t now_us() { return now_us_; }
  uint32_t timer_ticks() {  // [ns], compute time only
    timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<uint32_t>(static_cast<uint64_t>(t.tv_sec) * 1000000000ull +
                                 static_cast<uint64_t>(t.tv_nsec));
  }
  void read_joints(firmware::JointSample* s) { *s = joints_; }
  void read_target(float target[3]) {
    for (int a = 0; a < 3; ++a) target[a] = target_[a];
  }
  void read_obstacle(firmware::ObstacleSample* s) { *s = obstacle_; }
  void write_command(const float qdot[ur5e::kNumJoints]) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) command_[j] = qdot[j];
  }

  const float* command() const { return command_; }
  const firmware::ObstacleSample& obstacle() const { return obstacle_; }
  const firmware::JointSample& joints() const { return joints_; }

 private:
  uint32_t now_us_ = 0;
  firmware::JointSample joints_ = {};
  firmware::ObstacleSample obstacle_ = {};
  float target_[3] = {};
  float command_[ur5e::kNumJoints] = {};
};

}  // namespace ur
}  // namespace evade
