// Deterministic tanh: error bound against double std::tanh, symmetry, monotonicity, special
// values and golden output bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "evade/runtime/det_tanh.hpp"
#include "evade/runtime/float_bits.hpp"

namespace {

uint32_t bits(float v) {
  return evade::float_bits(v);
}
float from_bits(uint32_t u) {
  return evade::float_from_bits(u);
}

double error(float x) {
  return std::fabs(static_cast<double>(evade::det_tanh(x)) - std::tanh(static_cast<double>(x)));
}

TEST(DetTanh, ErrorBoundOnDenseGrid) {
  double max_err = 0.0;
  const long n = 1000000;
  for (long i = -n; i <= n; ++i)
    max_err = std::fmax(max_err, error(static_cast<float>(i * (12.0 / n))));
  EXPECT_LE(max_err, evade::kDetTanhMaxError);
  EXPECT_GT(max_err, 1e-9);  // a float result cannot be better than its rounding
}

// Every float in [0.5, 1): the range of the measured worst case (7.93e-8 at 0.6283, where the
// exp form takes over from the polynomial; docs/arithmetic.md has the exhaustive sweep).
TEST(DetTanh, ErrorBoundExhaustiveAroundTheSwitch) {
  double max_err = 0.0;
  for (uint32_t b = bits(0.5f); b < bits(1.0f); ++b)
    max_err = std::fmax(max_err, error(from_bits(b)));
  EXPECT_LE(max_err, evade::kDetTanhMaxError);
  EXPECT_GT(max_err, 7.0e-8);
}

TEST(DetTanh, OddAndMonotonicNearBranchPoints) {
  for (const float centre : {evade::kDetTanhPolyLimit, evade::kDetTanhSaturation}) {
    float prev = evade::det_tanh(from_bits(bits(centre) - 100000));
    for (uint32_t b = bits(centre) - 100000; b < bits(centre) + 100000; ++b) {
      const float x = from_bits(b);
      const float y = evade::det_tanh(x);
      ASSERT_GE(y, prev) << x;
      ASSERT_EQ(bits(evade::det_tanh(-x)), bits(-y)) << x;
      ASSERT_LE(y, 1.0f);
      prev = y;
    }
  }
}

TEST(DetTanh, SpecialValues) {
  EXPECT_TRUE(std::isnan(evade::det_tanh(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(evade::det_tanh(std::numeric_limits<float>::infinity()), 1.0f);
  EXPECT_EQ(evade::det_tanh(-std::numeric_limits<float>::infinity()), -1.0f);
  EXPECT_EQ(bits(evade::det_tanh(-0.0f)), bits(-0.0f));
  EXPECT_EQ(bits(evade::det_tanh(0.0f)), bits(0.0f));
  const float tiny = std::numeric_limits<float>::denorm_min();
  EXPECT_EQ(evade::det_tanh(tiny), tiny);
  EXPECT_EQ(evade::det_tanh(-tiny), -tiny);
  EXPECT_EQ(evade::det_tanh(std::numeric_limits<float>::max()), 1.0f);
  EXPECT_EQ(evade::det_tanh(evade::kDetTanhSaturation), 1.0f);
  EXPECT_LT(evade::det_tanh(from_bits(bits(evade::kDetTanhSaturation) - 1)), 1.0f);
}

TEST(DetTanh, Pow2IsExact) {
  for (int k = -126; k <= 127; ++k) EXPECT_EQ(evade::det_pow2(k), std::ldexp(1.0f, k)) << k;
}

TEST(DetTanh, GoldenBits) {
  // Recorded from this implementation on x86-64; every IEEE-754 binary32 platform must agree
  // (the cross-compiler matrix checks generated code, which calls it, on aarch64 and Arm).
  struct Golden {
    uint32_t x, y;
  };
  const Golden golden[] = {
      {0x00000000u, 0x00000000u},  // 0 -> 0 (std 0)
      {0x80000000u, 0x80000000u},  // -0 -> -0 (std -0)
      {0x0da24260u, 0x0da24260u},  // 1e-30 -> 1e-30 (std 1e-30)
      {0x2edbe6ffu, 0x2edbe6ffu},  // 1.00000001e-10 -> 1.00000001e-10 (std 1.00000001e-10)
      {0x3a83126fu, 0x3a83126cu},  // 0.00100000005 -> 0.000999999698 (std 0.000999999714)
      {0x3dcccccdu, 0x3dcc1ebcu},  // 0.100000001 -> 0.0996679962 (std 0.0996679961)
      {0xbe800000u, 0xbe7acbf5u},  // -0.25 -> -0.244918659 (std -0.244918662)
      {0x3f000000u, 0x3eec9a9fu},  // 0.5 -> 0.462117165 (std 0.462117157)
      {0x3f1ffffeu, 0x3f0dfa3eu},  // 0.624999881 -> 0.554599643 (std 0.55459964)
      {0x3f200000u, 0x3f0dfa40u},  // 0.625 -> 0.554599762 (std 0.554599722)
      {0xbf200000u, 0xbf0dfa40u},  // -0.625 -> -0.554599762 (std -0.554599722)
      {0x3f333333u, 0x3f1ab7d9u},  // 0.699999988 -> 0.604367793 (std 0.60436777)
      {0x3f800000u, 0x3f42f7d6u},  // 1 -> 0.761594176 (std 0.761594156)
      {0xbf800000u, 0xbf42f7d6u},  // -1 -> -0.761594176 (std -0.761594156)
      {0x3fc00000u, 0x3f67b7ccu},  // 1.5 -> 0.905148268 (std 0.905148254)
      {0x40000000u, 0x3f76ca83u},  // 2 -> 0.964027584 (std 0.96402758)
      {0xc0400000u, 0xbf7ebbe9u},  // -3 -> -0.995054781 (std -0.995054754)
      {0x40800000u, 0x3f7fd40cu},  // 4 -> 0.999329329 (std 0.9993293)
      {0x40b00000u, 0x3f7ffdd0u},  // 5.5 -> 0.999966621 (std 0.999966597)
      {0x40e00000u, 0x3f7fffe4u},  // 7 -> 0.999998331 (std 0.999998337)
      {0x410fffffu, 0x3f7fffffu},  // 8.99999905 -> 0.99999994 (std 0.99999997)
      {0x41100000u, 0x3f800000u},  // 9 -> 1 (std 0.99999997)
      {0xc1100000u, 0xbf800000u},  // -9 -> -1 (std -0.99999997)
      {0x41a00000u, 0x3f800000u},  // 20 -> 1 (std 1)
      {0x7149f2cau, 0x3f800000u},  // 1.00000002e+30 -> 1 (std 1)
  };
  for (const Golden& g : golden)
    EXPECT_EQ(bits(evade::det_tanh(from_bits(g.x))), g.y) << "tanh(" << from_bits(g.x) << ")";
}

}  // namespace
