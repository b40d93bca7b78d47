// Deterministic float math for the bit-exact path: sin/cos from + - * / only.
//
// Range reduction: k = nearest integer to x * 2/pi, r = x - k*pi/2 with pi/2 split in three floats
// (Cody-Waite; the first two have trailing zero bits so k*P1 and k*P2 are exact for |k| < 2^15).
// Then minimax polynomials on |r| <= pi/4 (Cephes sinf/cosf coefficients) and a quadrant swap.
// Every operation is a separately rounded IEEE-754 binary32 op, so the result bits are the same on
// every conforming platform (docs/arithmetic.md). Measured error against double std::sin/cos over
// [-4 pi, 4 pi]: see kDetSinCosMaxError (asserted by tests/test_det_math.cpp).
#pragma once

// std::sin/cos serve only the template sin_cos below, for double and ceres::Jet (host side). The
// float overload is det_sin_cos, which calls no libm (firmware_m7_image fails on sinf/cosf).
#include <cmath>
#include <cstdint>
#include <limits>

#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

// Largest |x| the reduction accepts; outside it (or for NaN/Inf) both outputs are NaN.
constexpr float kDetSinCosMaxArgument = 16384.0f;
// Max |det - std| (double reference) over [-4 pi, 4 pi], measured on a dense grid.
constexpr double kDetSinCosMaxError = 1.2e-7;

inline void det_sin_cos(float x, float* s, float* c) noexcept {
  if (!(x >= -kDetSinCosMaxArgument && x <= kDetSinCosMaxArgument)) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    *s = nan;
    *c = nan;
    return;
  }
  constexpr float kTwoOverPi = 0.636619772367581343f;
  constexpr float kP1 = 1.5703125f;                // 8 significant bits
  constexpr float kP2 = 4.837512969970703125e-4f;  // 13 significant bits
  constexpr float kP3 = 7.549789954891882e-8f;     // rest of pi/2
  const float t = x * kTwoOverPi;
  // Round half away from zero; conversion truncates toward zero (well defined in range).
  const int32_t k = static_cast<int32_t>(t >= 0.0f ? t + 0.5f : t - 0.5f);
  const float kf = static_cast<float>(k);
  const float r = ((x - kf * kP1) - kf * kP2) - kf * kP3;
  const float z = r * r;
  // sin(r) = r + r^3 (s1 + z (s2 + z s3)),  cos(r) = 1 - z/2 + z^2 (c1 + z (c2 + z c3))
  const float sin_r =
      r + (r * z) * ((-1.6666654611e-1f) + z * (8.3321608736e-3f + z * (-1.9515295891e-4f)));
  const float cos_r =
      (1.0f - 0.5f * z) +
      (z * z) * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
  switch (static_cast<uint32_t>(k) & 3u) {
    case 0:
      *s = sin_r;
      *c = cos_r;
      break;
    case 1:
      *s = cos_r;
      *c = -sin_r;
      break;
    case 2:
      *s = -sin_r;
      *c = -cos_r;
      break;
    default:
      *s = -cos_r;
      *c = sin_r;
      break;
  }
}

// Generic sin/cos used by the templated kinematics: float takes the deterministic path above,
// other scalars (double, ceres::Jet) use their own sin/cos found by argument-dependent lookup.
inline void sin_cos(float x, float* s, float* c) noexcept {
  det_sin_cos(x, s, c);
}

template <class T>
inline void sin_cos(const T& x, T* s, T* c) {
  using std::cos;
  using std::sin;
  *s = sin(x);
  *c = cos(x);
}

}  // namespace evade
EVADE_STRICT_FP_END
