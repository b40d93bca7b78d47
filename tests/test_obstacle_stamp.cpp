// The obstacle measurement's capture stamp that the simulated HALs report (obstacle_stamp.hpp):
// fixed from the cycle a measurement arrives until the next one, so the firmware's "new
// measurement" test (a changed stamp) agrees with RawInputs.obstacle_new.
#include <gtest/gtest.h>

#include <cstdint>

#include "evade/runtime/obstacle_stamp.hpp"

namespace {

TEST(ObstacleStamp, RoundsTheAgeToTheMicrosecond) {
  EXPECT_EQ(evade::obstacle_capture_stamp_us(100000u, 0.0f), 100000u);
  EXPECT_EQ(evade::obstacle_capture_stamp_us(100000u, 0.0400004f), 60000u);
  EXPECT_EQ(evade::obstacle_capture_stamp_us(100000u, 0.0400006f), 59999u);
  // Older than the clock: wraps, as the HAL's 32-bit microsecond clock does.
  EXPECT_EQ(evade::obstacle_capture_stamp_us(10000u, 0.04f), 10000u - 40000u);
}

// A 30 Hz measurement aging over 100 Hz cycles: now - age recomputed every cycle moves by a
// microsecond for some capture times (age is a float); the stamper's does not move.
TEST(ObstacleStamp, HeldUntilTheNextMeasurement) {
  int recomputed_moved = 0, held_moved = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double capture = 0.1 + trial * 0.0123457;  // not on the microsecond grid
    evade::ObstacleStamper stamper;
    evade::RawInputs in{};
    uint32_t first_recomputed = 0, first_held = 0;
    for (int k = 0; k < 4; ++k) {
      const double now = capture + 0.040 + 0.010 * k;  // 40 ms latency, then 3 more cycles
      const uint32_t now_us = static_cast<uint32_t>(now * 1e6 + 0.5);
      in.obstacle_age = static_cast<float>(now - capture);
      in.obstacle_new = k == 0 ? 1u : 0u;
      const uint32_t recomputed = evade::obstacle_capture_stamp_us(now_us, in.obstacle_age);
      const uint32_t held = stamper.stamp_us(in, now_us);
      if (k == 0) {
        first_recomputed = recomputed;
        first_held = held;
        EXPECT_EQ(held, recomputed);
      }
      recomputed_moved += recomputed != first_recomputed;
      held_moved += held != first_held;
    }
  }
  EXPECT_GT(recomputed_moved, 0);  // the case the stamper exists for does occur
  EXPECT_EQ(held_moved, 0);
}

TEST(ObstacleStamp, ANewMeasurementOrAResetTakesANewStamp) {
  evade::ObstacleStamper stamper;
  evade::RawInputs in{};
  in.obstacle_age = 0.05f;
  EXPECT_EQ(stamper.stamp_us(in, 100000u), 50000u);  // the first cycle, even if not new
  in.obstacle_age = 0.06f;
  EXPECT_EQ(stamper.stamp_us(in, 110000u), 50000u);
  in.obstacle_age = 0.04f;
  in.obstacle_new = 1;
  EXPECT_EQ(stamper.stamp_us(in, 120000u), 80000u);
  stamper.reset();
  in.obstacle_new = 0;
  in.obstacle_age = 0.0f;
  EXPECT_EQ(stamper.stamp_us(in, 5000u), 5000u);
}

}  // namespace
