// The hardware abstraction: what the controller reads and writes each cycle.
//
// A port (host SIL, a board) implements a HAL class with these members; firmware_cycle() is a
// template on it, so calls are direct and the call graph is static (stack analysis, inlining):
//
//   uint32_t now_us();                         control clock [us], free-running, wraps at 2^32
//   uint32_t timer_ticks();                    compute-time timer (cycle statistics only)
//   void read_joints(JointSample* out);        latest measured joint angles and their stamp
//   void read_target(float target[3]);         target position [m], base frame
//   void read_obstacle(ObstacleSample* out);   latest obstacle estimate and its stamp
//   void write_command(const float qdot[6]);   joint velocity command [rad/s]
//
// Stamps are in the now_us() clock; the supervisor's watchdog compares them with now_us().
#pragma once

#include <cstdint>

#include "evade/runtime/ur5e.hpp"

namespace evade {
namespace firmware {

struct JointSample {
  float q[ur5e::kNumJoints];  // [rad]
  uint32_t stamp_us;          // when measured
};

struct ObstacleSample {
  float centre[3];    // [m], base frame
  float radius;       // [m]
  uint32_t stamp_us;  // when observed
};

// Everything one cycle reads, in the order firmware_cycle() reads it.
struct CycleInputs {
  uint32_t now_us;
  JointSample joints;
  float target[3];
  ObstacleSample obstacle;
};

}  // namespace firmware
}  // namespace evade
