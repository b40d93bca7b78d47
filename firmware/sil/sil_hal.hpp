// The host software-in-the-loop HAL: the MuJoCo benchmark environment's noisy inputs of this
// cycle, stamped with the simulated clock (joints fresh every cycle; the obstacle captured its
// perception age ago, as in `policy+apf:`), and the
// command kept for the environment. The compute timer is the host's steady clock [ns].
#pragma once

#include <chrono>
#include <cstdint>

#include "evade/firmware/hal.hpp"
#include "evade/runtime/observation.hpp"
#include "evade/runtime/obstacle_stamp.hpp"

namespace evade {
namespace firmware {

class SilHal {
 public:
  // Before an episode's first cycle.
  void reset() { obstacle_stamper_.reset(); }
  // This cycle's inputs, observed at now_us.
  void set_inputs(const RawInputs& in, uint32_t now_us) {
    in_ = in;
    now_us_ = now_us;
    obstacle_stamp_us_ = obstacle_stamper_.stamp_us(in, now_us);
  }

  uint32_t now_us() { return now_us_; }
  uint32_t timer_ticks() {
    return static_cast<uint32_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::steady_clock::now().time_since_epoch())
                                     .count());
  }
  void read_joints(JointSample* s) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) s->q[j] = in_.q[j];
    s->stamp_us = now_us_;
  }
  void read_target(float target[3]) {
    for (int a = 0; a < 3; ++a) target[a] = in_.target[a];
  }
  void read_obstacle(ObstacleSample* s) {
    for (int a = 0; a < 3; ++a) s->centre[a] = in_.obstacle_centre[a];
    s->radius = in_.obstacle_radius;
    // Captured obstacle_age ago when it arrived (ideal perception: fresh every cycle).
    s->stamp_us = obstacle_stamp_us_;
  }
  void write_command(const float qdot[ur5e::kNumJoints]) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) command_[j] = qdot[j];
  }

  const float* command() const { return command_; }

 private:
  RawInputs in_ = {};
  uint32_t now_us_ = 0;
  ObstacleStamper obstacle_stamper_;
  uint32_t obstacle_stamp_us_ = 0;
  float command_[ur5e::kNumJoints] = {};
};

}  // namespace firmware
}  // namespace evade
