// Finiteness test of the runtime's bit-exact code: v - v is +0 exactly for every finite v and NaN
// for NaN and +-Inf, so the comparison is false for those. No libm, and (unlike std::isfinite)
// it stays a real test in a file that someone compiles with -ffinite-math-only by mistake.
#pragma once

namespace evade {

inline bool is_finite(float v) noexcept {
  return v - v == 0.0f;
}

}  // namespace evade
