// Deterministic sin/cos: error bound against double std::sin/cos and golden output bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "evade/runtime/det_math.hpp"
#include "evade/runtime/float_bits.hpp"

namespace {

uint32_t bits(float v) {
  return evade::float_bits(v);
}
float from_bits(uint32_t u) {
  return evade::float_from_bits(u);
}

TEST(DetSinCos, ErrorBoundOverFourPi) {
  const double kPi = 3.14159265358979323846;
  double max_err = 0.0;
  const long n = 400000;
  for (long i = -n; i <= n; ++i) {
    const float x = static_cast<float>(i * (4.0 * kPi / n));
    float s, c;
    evade::det_sin_cos(x, &s, &c);
    max_err = std::fmax(max_err, std::fabs(s - std::sin(static_cast<double>(x))));
    max_err = std::fmax(max_err, std::fabs(c - std::cos(static_cast<double>(x))));
  }
  EXPECT_LE(max_err, evade::kDetSinCosMaxError);
  EXPECT_GT(max_err, 1e-9);  // a float result cannot be better than its rounding
}

TEST(DetSinCos, GoldenBits) {
  // Recorded from this implementation on x86-64; every IEEE-754 binary32 platform must agree.
  struct Golden {
    uint32_t x, s, c;
  };
  const Golden golden[] = {
      {0x00000000u, 0x00000000u, 0x3f800000u}, {0x80000000u, 0x00000000u, 0x3f800000u},
      {0x322bcc77u, 0x322bcc77u, 0x3f800000u}, {0x3f000000u, 0x3ef57744u, 0x3f60a940u},
      {0xbf000000u, 0xbef57744u, 0x3f60a940u}, {0x3f490fdau, 0x3f3504f2u, 0x3f3504f3u},
      {0x3f800000u, 0x3f576aa5u, 0x3f0a5140u}, {0x3fc90fdbu, 0x3f800000u, 0xb33bbd2eu},
      {0x40000000u, 0x3f68c7b7u, 0xbed51132u}, {0x4022a974u, 0x3f108c6au, 0xbf534931u},
      {0x40490fdbu, 0xb3bbbd2eu, 0xbf800000u}, {0xc0490fdbu, 0x33bbbd2eu, 0xbf800000u},
      {0x40800000u, 0xbf41bdcfu, 0xbf275530u}, {0xc0800000u, 0x3f41bdcfu, 0xbf275530u},
      {0x40b00000u, 0xbf349e4au, 0x3f356b62u}, {0x40c90fdbu, 0x343bbd2eu, 0x3f800000u},
      {0xc0c90fdbu, 0xb43bbd2eu, 0x3f800000u}, {0x40e00000u, 0x3f283046u, 0x3f40ffbdu},
      {0x4116cbe4u, 0xb2ccde20u, 0xbf800000u}, {0xc1200000u, 0x3f0b44f7u, 0xbf56cd64u},
      {0x41490fdbu, 0x34bbbd2eu, 0x3f800000u}, {0xc1490fdbu, 0xb4bbbd2eu, 0x3f800000u},
      {0x42c80000u, 0xbf01a12eu, 0x3f5cc0eeu}, {0xc49a5000u, 0xbe14e299u, 0xbf7d4797u},
  };
  for (const Golden& g : golden) {
    float s, c;
    evade::det_sin_cos(from_bits(g.x), &s, &c);
    EXPECT_EQ(bits(s), g.s) << "sin(" << from_bits(g.x) << ")";
    EXPECT_EQ(bits(c), g.c) << "cos(" << from_bits(g.x) << ")";
  }
}

TEST(DetSinCos, NonFiniteAndHugeGiveNaN) {
  const float bad[] = {std::nanf(""), INFINITY, -INFINITY, 1e6f, -1e6f};
  for (float x : bad) {
    float s = 0, c = 0;
    evade::det_sin_cos(x, &s, &c);
    EXPECT_TRUE(std::isnan(s)) << x;
    EXPECT_TRUE(std::isnan(c)) << x;
  }
}

}  // namespace
