// IEEE-754 fusedMultiplyAdd for binary32, bit-identical on every target (docs/arithmetic.md, the
// `fma` arithmetic): fma(a, b, c) = a * b + c rounded once, to nearest even.
//
//  * policy_fmaf_software: correctly rounded from + - * in double and bit operations only, no
//    libm (newlib's fmaf is double arithmetic rounded twice, not correctly rounded; the Cortex-M
//    images must not link libm at all). The product of two floats is exact in double; the sum
//    is made exact with TwoSum and rounded to odd, and a 53-bit round-to-odd value rounds to the
//    correctly rounded float (Boldo and Melquiond, "Emulation of FMA and correctly rounded sums",
//    IEEE Trans. Computers 57(4), 2008).
//  * policy_fmaf: the fused multiply-add instruction where the target has one (x86-64 with FMA,
//    aarch64, Armv7 VFPv4, Cortex-M4F / M7: GCC and clang emit __builtin_fmaf inline), else the
//    software form. The same bits either way.
//  * On x86-64 built without -mfma, the policy kernels compile a second, target("fma") copy and
//    choose it at run time when the CPU has FMA (EVADE_FMA_X86_DISPATCH, policy_cpu_has_fma);
//    a CPU without it runs the software form.
// -DEVADE_FMA_SOFTWARE forces the software form everywhere (the bit-exactness matrix uses it).
#pragma once

#include <cstdint>
#include <cstring>

#include "evade/runtime/strict_fp.hpp"

#if defined(EVADE_FMA_SOFTWARE)
#define EVADE_FMA_HARDWARE 0
#elif defined(__FMA__) || defined(__ARM_FEATURE_FMA) || defined(__aarch64__) || \
    defined(__FP_FAST_FMAF)
#define EVADE_FMA_HARDWARE 1
#else
#define EVADE_FMA_HARDWARE 0
#endif

#if !EVADE_FMA_HARDWARE && !defined(EVADE_FMA_SOFTWARE) && defined(__x86_64__) && defined(__GNUC__)
#define EVADE_FMA_X86_DISPATCH 1
#define EVADE_FMA_X86_TARGET __attribute__((target("fma")))
#else
#define EVADE_FMA_X86_DISPATCH 0
#define EVADE_FMA_X86_TARGET
#endif

EVADE_STRICT_FP_BEGIN
namespace evade {

// fma(a, b, c), correctly rounded, NaN/Inf and signed zeros as IEEE-754 fusedMultiplyAdd.
inline float policy_fmaf_software(float a, float b, float c) noexcept {
  const double p = static_cast<double>(a) * static_cast<double>(b);  // exact for finite a, b
  const double dc = static_cast<double>(c);
  const double s = p + dc;
  // A non-finite operand (or product): the double result is already the IEEE one (Inf * 0 and
  // Inf - Inf give NaN, an infinite c wins over a finite product, NaN propagates).
  if (!(p - p == 0.0) || !(dc - dc == 0.0)) return static_cast<float>(s);
  // TwoSum: s + e = p + c exactly (no overflow: |p| < 2^256, |c| < 2^128).
  const double bv = s - p;
  const double e = (p - (s - bv)) + (dc - bv);
  double odd = s;
  if (e != 0.0) {
    uint64_t bits;
    std::memcpy(&bits, &s, sizeof bits);
    // Round to odd: an inexact s with an even significand moves one ulp towards the exact sum
    // (s != 0 here: a sum that rounds to 0 is exact).
    if ((bits & 1u) == 0u) {
      bits = (s > 0.0) == (e > 0.0) ? bits + 1u : bits - 1u;
      std::memcpy(&odd, &bits, sizeof odd);
    }
  }
  return static_cast<float>(odd);  // round to nearest even, once
}

// fma(a, b, c): the instruction where the target has one, else the software form.
inline float policy_fmaf(float a, float b, float c) noexcept {
#if EVADE_FMA_HARDWARE
  return __builtin_fmaf(a, b, c);
#else
  return policy_fmaf_software(a, b, c);
#endif
}

#if EVADE_FMA_X86_DISPATCH
// True if the CPU runs FMA instructions (and the OS saves the AVX state): GCC's and clang's
// CPU model, set up before main by libgcc / compiler-rt.
inline bool policy_cpu_has_fma() noexcept {
  return __builtin_cpu_supports("fma");
}
#endif

}  // namespace evade
EVADE_STRICT_FP_END
