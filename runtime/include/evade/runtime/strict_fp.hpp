// Strict floating point for the bit-exact path.
//
// Bit-exact results need every + - * / rounded separately (IEEE-754 binary32, round to nearest
// even). Two compiler features break that and are shut off here:
//  * -ffast-math reassociates and approximates: refused outright.
//  * Contraction of a*b+c into one fused multiply-add: GCC does it across statements by default
//    (-ffp-contract=fast) whenever the target has FMA (-march=native, Cortex-M7 FPv5, aarch64);
//    clang does it inside one expression (-ffp-contract=on).
// EVADE_STRICT_FP_BEGIN/END bracket the runtime's headers. GCC decides contraction per function
// *after* inlining, so a translation unit that must be bit-exact also has to be compiled with
// -ffp-contract=off (the evade::runtime CMake target adds it) or start with EVADE_STRICT_FP_FILE.
// docs/arithmetic.md has the full rules.
#pragma once

#if defined(__FAST_MATH__)
#error "evade: -ffast-math breaks the bit-exact arithmetic (see docs/arithmetic.md)"
#endif

#if defined(__clang__)
#define EVADE_STRICT_FP_BEGIN _Pragma("float_control(push)") _Pragma("clang fp contract(off)")
#define EVADE_STRICT_FP_END _Pragma("float_control(pop)")
#define EVADE_STRICT_FP_FILE _Pragma("clang fp contract(off)")
#elif defined(__GNUC__)
#define EVADE_STRICT_FP_BEGIN \
  _Pragma("GCC push_options") _Pragma("GCC optimize(\"fp-contract=off\")")
#define EVADE_STRICT_FP_END _Pragma("GCC pop_options")
#define EVADE_STRICT_FP_FILE _Pragma("GCC optimize(\"fp-contract=off\")")
#else
#define EVADE_STRICT_FP_BEGIN
#define EVADE_STRICT_FP_END
#define EVADE_STRICT_FP_FILE
#endif
