// Deterministic tanh for the bit-exact path: + - * / only, plus one exact power-of-two scale.
//
// |x| < 0.625: odd minimax polynomial x + x^3 P(x^2) (Cephes tanhf coefficients).
// 0.625 <= |x| < 9: tanh|x| = 1 - 2 / (exp(2|x|) + 1), with exp(t) = 2^k exp(r), k = round(t / ln
// 2),
//   r = t - k ln 2 (Cody-Waite, ln 2 split in two floats, k*kLn2Hi exact), exp(r) by the Cephes
//   expf polynomial on |r| <= ln(2)/2 and 2^k built from its exponent bits (exact).
// |x| >= 9: +-1 (tanh(9) = 1 - 3.05e-8 is within one float step of 1). NaN in, NaN out; +-0 kept.
// Odd (det_tanh(-x) == -det_tanh(x)) and monotonic (both checked for every float in [0, 9.5]).
// Every operation is a separately rounded IEEE-754 binary32 op, so the result bits are the same on
// every conforming platform (docs/arithmetic.md). Error bound: kDetTanhMaxError, asserted by
// tests/test_det_tanh.cpp.
#pragma once

#include <cstdint>
#include <cstring>

#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr float kDetTanhPolyLimit = 0.625f;  // below: polynomial; above: exp form
constexpr float kDetTanhSaturation = 9.0f;   // at and above: +-1
// Max |det_tanh(x) - tanh(x)| (double reference) over every float in [-9.5, 9.5] (exhaustive).
constexpr double kDetTanhMaxError = 8.0e-8;  // measured: 7.93e-8 at x = 0.6283

// 2^k for -126 <= k <= 127, exactly, from the exponent bits.
inline float det_pow2(int32_t k) noexcept {
  const uint32_t bits = static_cast<uint32_t>(k + 127) << 23;
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

// exp(t) for 0 <= t <= 18 (the range det_tanh needs).
inline float det_exp_tanh_range(float t) noexcept {
  constexpr float kLog2e = 1.44269504088896341f;
  constexpr float kLn2Hi = 0.693359375f;     // 9 significant bits: k * kLn2Hi is exact
  constexpr float kLn2Lo = -2.12194440e-4f;  // ln 2 - kLn2Hi
  const int32_t k = static_cast<int32_t>(t * kLog2e + 0.5f);  // t >= 0: truncation rounds
  const float kf = static_cast<float>(k);
  const float r = (t - kf * kLn2Hi) - kf * kLn2Lo;
  const float z = r * r;
  // Horner, one rounded multiply and add per step.
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float exp_r = (p * z + r) + 1.0f;
  return exp_r * det_pow2(k);
}

inline float det_tanh(float x) noexcept {
  if (x != x || x == 0.0f) return x;  // NaN; +-0 (keeps the sign of zero)
  const float a = x < 0.0f ? -x : x;
  if (a < kDetTanhPolyLimit) {
    // Computed on x itself, so the sign is kept; for |x| < 2^-12 the correction vanishes.
    const float z = x * x;
    float p = -5.70498872745e-3f;
    p = p * z + 2.06390887954e-2f;
    p = p * z - 5.37397155531e-2f;
    p = p * z + 1.33314422036e-1f;
    p = p * z - 3.33332819422e-1f;
    return x + (x * z) * p;
  }
  if (a >= kDetTanhSaturation) return x < 0.0f ? -1.0f : 1.0f;
  const float e = det_exp_tanh_range(a + a);
  const float t = 1.0f - 2.0f / (e + 1.0f);
  return x < 0.0f ? -t : t;
}

}  // namespace evade
EVADE_STRICT_FP_END
