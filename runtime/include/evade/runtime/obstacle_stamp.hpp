// The capture stamp a HAL reports for the obstacle measurement of RawInputs: the simulated
// controllers (the firmware's SIL HAL, policy+apf's supervisor) and evade-ursim's perception
// packets turn the benchmark's `obstacle_age` into the stamp a real perception system sends.
//
// The stamp is fixed when a measurement arrives (obstacle_new, or the first cycle) and held until
// the next one: recomputing now - age every cycle could move it by a microsecond between cycles
// of the same measurement (age is a float), which the firmware would take for a fresh arrival.
// Header-only arithmetic on integers and one float: no heap, no exceptions, no libm.
#pragma once

#include <cstdint>

#include "evade/runtime/observation.hpp"

namespace evade {

// now_us - obstacle_age, rounded to the microsecond (wrapping, as the HAL's clock).
inline uint32_t obstacle_capture_stamp_us(uint32_t now_us, float obstacle_age) noexcept {
  return now_us - static_cast<uint32_t>(obstacle_age * 1e6f + 0.5f);
}

class ObstacleStamper {
 public:
  void reset() noexcept { has_stamp_ = false; }
  // The stamp of in's measurement, observed at now_us.
  uint32_t stamp_us(const RawInputs& in, uint32_t now_us) noexcept {
    if (in.obstacle_new != 0 || !has_stamp_) {
      stamp_us_ = obstacle_capture_stamp_us(now_us, in.obstacle_age);
      has_stamp_ = true;
    }
    return stamp_us_;
  }

 private:
  uint32_t stamp_us_ = 0;
  bool has_stamp_ = false;
};

}  // namespace evade
