// SplitMix64 against the reference implementation's published outputs (Vigna, splitmix64.c,
// seed 1234567), so golden vectors and seeded episodes cannot drift with a refactor.
#include <gtest/gtest.h>

#include <cstdint>

#include "evade/runtime/splitmix64.hpp"

namespace {

TEST(SplitMix64, MatchesTheReferenceOutputs) {
  evade::SplitMix64 rng(1234567);
  EXPECT_EQ(rng.next(), 6457827717110365317ull);
  EXPECT_EQ(rng.next(), 3203168211198807973ull);
  EXPECT_EQ(rng.next(), 9817491932198370423ull);
  evade::SplitMix64 zero(0);
  EXPECT_EQ(zero.next(), 0xE220A8397B1DCDAFull);
}

TEST(SplitMix64, UnitUsesTheTop53Bits) {
  evade::SplitMix64 a(7), b(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.unit();
    EXPECT_EQ(u, static_cast<double>(b.next() >> 11) * 0x1.0p-53);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  evade::SplitMix64 c(9), d(9);
  EXPECT_EQ(c.uniform(-2.0, 3.0), -2.0 + 5.0 * d.unit());
}

}  // namespace
