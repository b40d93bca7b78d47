// The policy network's kernels in the canonical arithmetic (docs/arithmetic.md), in two forms that
// give identical bits: runtime-size loops for the reference evaluator (policy_eval.hpp) and
// fixed-size panel loops for generated code. Heap-free; the caller owns every buffer.
//
// Dense layer: y[j] = b[j] + W[j][0] x[0] + W[j][1] x[1] + ... summed left to right. The
// arithmetic (PolicyArithmetic) says how each step acc <- acc + w x rounds: `strict`, the product
// and the sum rounded separately; `fma`, one fused multiply-add fma(w, x, acc), rounded once
// (fused_multiply_add.hpp). Both forms keep that order per output and differ only in which
// outputs they update together:
//  * input-major weights wt[i][j] = W[j][i] ([in][out]): y += wt[i] * x[i] for i = 0, 1, ...
//    (outputs are independent, so compilers vectorise across j without reassociating);
//  * panels: the outputs split into blocks of kPolicyPanelWidth (the last may be narrower), each
//    block's weights stored input-major and contiguous, [in][width]. A block's accumulators stay
//    in registers for the whole input loop and the weights stream from memory in order.
// The panel form also takes int8 weights with one float scale per output (a quantized model,
// quantized_weight.hpp): each step uses w = policy_dequantize(q, scale[j]), the weight the
// reference evaluator runs on, so the bits are those of the float form over those weights.
#pragma once

#include <cstdint>

#include "evade/runtime/fused_multiply_add.hpp"
#include "evade/runtime/quantized_weight.hpp"
#include "evade/runtime/strict_fp.hpp"

// The loops are EVADE_ALWAYS_INLINE so that they take the instruction set of the function they
// are inlined into (the target("fma") kernels below).
// Generated code puts each layer in a function of its own, marked EVADE_NOINLINE: with several
// layers inlined into one function GCC keeps the panel accumulators in memory instead of
// registers (measured: 1.8x slower with AVX-512).
#if defined(__GNUC__)
#define EVADE_NOINLINE __attribute__((noinline))
#define EVADE_ALWAYS_INLINE __attribute__((always_inline))
#else
#define EVADE_NOINLINE
#define EVADE_ALWAYS_INLINE
#endif

EVADE_STRICT_FP_BEGIN
namespace evade {

// Outputs per panel by default: 8 SSE registers of accumulators (x86-64 baseline has 16), 2
// AVX-512 ones. The generator can lay a model out in other widths (evade-codegen --panel-width:
// e.g. 16 on a Cortex-M, whose FPU has 32 single-precision registers); the bits do not change.
constexpr int kPolicyPanelWidth = 32;
constexpr int kPolicyMaxPanelWidth = 256;

// How a dense layer's multiply-add step rounds (docs/arithmetic.md).
enum class PolicyArithmetic : int {
  kStrict = 0,  // acc + w * x: the product rounded, then the sum
  kFma = 1,     // fma(w, x, acc): rounded once
};

// "strict" / "fma", the names of evade-codegen --arithmetic.
constexpr const char* policy_arithmetic_name(PolicyArithmetic a) noexcept {
  return a == PolicyArithmetic::kFma ? "fma" : "strict";
}

// The arithmetic of a name; false (and *out unchanged) for any other text.
inline bool find_policy_arithmetic(const char* name, PolicyArithmetic* out) noexcept {
  for (int index = 0; index < 2; ++index) {
    const PolicyArithmetic a = static_cast<PolicyArithmetic>(index);
    const char* n = policy_arithmetic_name(a);
    int k = 0;
    while (n[k] != '\0' && name[k] == n[k]) ++k;
    if (n[k] == '\0' && name[k] == '\0') {
      *out = a;
      return true;
    }
  }
  return false;
}

// The multiply-add step in each implementation; all of one arithmetic give the same bits.
// kInstruction: apply() is the fused multiply-add instruction (the Cortex-M panel kernel below
// may stand in for it).
struct PolicyStrictStep {
  static constexpr bool kInstruction = false;
  EVADE_ALWAYS_INLINE static float apply(float acc, float w, float x) noexcept {
    return acc + w * x;
  }
};
struct PolicyFmaStep {  // the instruction where the target has one, else software
  static constexpr bool kInstruction = EVADE_FMA_HARDWARE != 0;
  EVADE_ALWAYS_INLINE static float apply(float acc, float w, float x) noexcept {
    return policy_fmaf(w, x, acc);
  }
};
struct PolicyFmaSoftwareStep {
  static constexpr bool kInstruction = false;
  EVADE_ALWAYS_INLINE static float apply(float acc, float w, float x) noexcept {
    return policy_fmaf_software(w, x, acc);
  }
};
#if EVADE_FMA_X86_DISPATCH
// Inlined into an EVADE_FMA_X86_TARGET function, __builtin_fmaf is the vfmadd instruction
// (anywhere else it would be a call to the C library's fmaf, which glibc rounds correctly too).
struct PolicyFmaX86Step {
  static constexpr bool kInstruction = false;
  EVADE_ALWAYS_INLINE static float apply(float acc, float w, float x) noexcept {
    return __builtin_fmaf(w, x, acc);
  }
};
#endif

// max(v, 0); NaN -> 0 and -0 -> +0, the same in every kernel.
inline float policy_relu(float v) noexcept {
  return v > 0.0f ? v : 0.0f;
}

// Observation normalisation: clip((o - mean) * inv_std, -clip, clip); NaN passes through.
inline float policy_normalise(float o, float mean, float inv_std, float clip) noexcept {
  const float z = (o - mean) * inv_std;
  return z < -clip ? -clip : (z > clip ? clip : z);
}

// True if any of x[0..n) is NaN or +-Inf (v - v is +0 exactly for every finite v).
inline bool policy_any_non_finite(const float* x, int n) noexcept {
  bool bad = false;
  for (int i = 0; i < n; ++i) bad = bad || !(x[i] - x[i] == 0.0f);
  return bad;
}

// Runtime-size dense layer over input-major weights wt [in][out] with the step Step; y must not
// alias x.
template <typename Step>
EVADE_ALWAYS_INLINE inline void policy_dense_input_major_with(int in, int out, const float* wt,
                                                              const float* b, const float* x,
                                                              float* y, bool relu) noexcept {
  for (int j = 0; j < out; ++j) y[j] = b[j];
  for (int i = 0; i < in; ++i) {
    const float xi = x[i];
    const float* w = wt + i * out;
    for (int j = 0; j < out; ++j) y[j] = Step::apply(y[j], w[j], xi);
  }
  if (relu)
    for (int j = 0; j < out; ++j) y[j] = policy_relu(y[j]);
}

#if EVADE_FMA_X86_DISPATCH
EVADE_FMA_X86_TARGET inline void policy_dense_input_major_x86_fma(int in, int out, const float* wt,
                                                                  const float* b, const float* x,
                                                                  float* y, bool relu) noexcept {
  policy_dense_input_major_with<PolicyFmaX86Step>(in, out, wt, b, x, y, relu);
}
#endif

// The same in the given arithmetic (the reference evaluator's form).
inline void policy_dense_input_major(
    int in, int out, const float* wt, const float* b, const float* x, float* y, bool relu,
    PolicyArithmetic arithmetic = PolicyArithmetic::kStrict) noexcept {
  if (arithmetic == PolicyArithmetic::kStrict) {
    policy_dense_input_major_with<PolicyStrictStep>(in, out, wt, b, x, y, relu);
    return;
  }
#if EVADE_FMA_X86_DISPATCH
  if (policy_cpu_has_fma()) {
    policy_dense_input_major_x86_fma(in, out, wt, b, x, y, relu);
    return;
  }
#endif
  policy_dense_input_major_with<PolicyFmaStep>(in, out, wt, b, x, y, relu);
}

#if defined(__GNUC__) && defined(__arm__) && defined(__ARM_ARCH_PROFILE) &&         \
    __ARM_ARCH_PROFILE == 'M' && defined(__ARM_FEATURE_FMA) && defined(__ARM_FP) && \
    (__ARM_FP & 4) && !defined(EVADE_NO_ASM_KERNELS)
#define EVADE_CORTEX_M_FMA_PANEL 1
// Cortex-M4F / M7 (FPv4-SP / FPv5, 32 single-precision registers), fma: one panel of 16 outputs
// with the accumulators in s0-s15 for the whole input loop, the input in s16 and the weights
// loaded 8 at a time into s17-s24 (vldmia). Per input 2 + 2 loads, 16 vfma.f32 and the loop: 21
// instructions for 16 multiply-adds, where GCC's code of the same loop takes 36 (a vldr per
// weight). vfma.f32 Sd, Sn, Sm is Sd + Sn * Sm rounded once: the same operation, order and bits
// as the C loop (the golden vectors check it on the target).
inline void policy_panel16_fma_cortex_m(const float* wp, const float* b, const float* x, float* y,
                                        int in) noexcept {
  asm volatile(
      "vldmia %[b], {s0-s15}\n"
      "1:\n"
      "vldmia %[x]!, {s16}\n"
      "vldmia %[w]!, {s17-s24}\n"
      "vfma.f32 s0, s17, s16\n"
      "vfma.f32 s1, s18, s16\n"
      "vfma.f32 s2, s19, s16\n"
      "vfma.f32 s3, s20, s16\n"
      "vfma.f32 s4, s21, s16\n"
      "vfma.f32 s5, s22, s16\n"
      "vfma.f32 s6, s23, s16\n"
      "vfma.f32 s7, s24, s16\n"
      "vldmia %[w]!, {s17-s24}\n"
      "vfma.f32 s8, s17, s16\n"
      "vfma.f32 s9, s18, s16\n"
      "vfma.f32 s10, s19, s16\n"
      "vfma.f32 s11, s20, s16\n"
      "vfma.f32 s12, s21, s16\n"
      "vfma.f32 s13, s22, s16\n"
      "vfma.f32 s14, s23, s16\n"
      "vfma.f32 s15, s24, s16\n"
      "subs %[n], %[n], #1\n"
      "bne 1b\n"
      "vstmia %[y], {s0-s15}\n"
      : [w] "+r"(wp), [x] "+r"(x), [n] "+r"(in)
      : [b] "r"(b), [y] "r"(y)
      : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13",
        "s14", "s15", "s16", "s17", "s18", "s19", "s20", "s21", "s22", "s23", "s24", "cc",
        "memory");
}
#else
#define EVADE_CORTEX_M_FMA_PANEL 0
#endif

// A panel's weight j of an input row: a float as stored, or an int8 times its output's scale.
EVADE_ALWAYS_INLINE inline float policy_panel_weight(const float* w, const float* /*scale*/,
                                                     int j) noexcept {
  return w[j];
}
EVADE_ALWAYS_INLINE inline float policy_panel_weight(const int8_t* w, const float* scale,
                                                     int j) noexcept {
  return policy_dequantize(w[j], scale[j]);
}

// One panel: Width outputs, weights wp [In][Width] (T = float, or int8_t with the panel's
// scale[Width]; scale is unused for float).
template <int In, int Width, bool Relu, typename Step, typename T>
EVADE_ALWAYS_INLINE inline void policy_dense_panel(const T* wp, const float* scale, const float* b,
                                                   const float* x, float* y) noexcept {
#if EVADE_CORTEX_M_FMA_PANEL
  if constexpr (Width == 16 && In > 0 && Step::kInstruction && sizeof(T) == sizeof(float)) {
    policy_panel16_fma_cortex_m(wp, b, x, y, In);
    if (Relu)
      for (int j = 0; j < Width; ++j) y[j] = policy_relu(y[j]);
    return;
  }
#endif
  float acc[Width];
  for (int j = 0; j < Width; ++j) acc[j] = b[j];
  for (int i = 0; i < In; ++i) {
    const float xi = x[i];
    const T* w = wp + i * Width;
    for (int j = 0; j < Width; ++j)
      acc[j] = Step::apply(acc[j], policy_panel_weight(w, scale, j), xi);
  }
  for (int j = 0; j < Width; ++j) y[j] = Relu ? policy_relu(acc[j]) : acc[j];
}

// A whole layer in panel layout with the step Step: panel p holds outputs [p * Width, ...) as
// [In][width] weights, panels one after the other (policy_panel_index gives the position); the
// scales (int8 weights only) are in output order, scale[Out].
template <int In, int Out, bool Relu, int Width, typename Step, typename T>
EVADE_ALWAYS_INLINE inline void policy_dense_panels_with(const T* w, const float* scale,
                                                         const float* b, const float* x,
                                                         float* y) noexcept {
  static_assert(Width >= 1 && Width <= kPolicyMaxPanelWidth, "panel width out of range");
  constexpr int kFull = Out / Width;
  constexpr int kRest = Out % Width;
  for (int p = 0; p < kFull; ++p)
    policy_dense_panel<In, Width, Relu, Step>(w + p * In * Width, scale ? scale + p * Width : scale,
                                              b + p * Width, x, y + p * Width);
  if constexpr (kRest > 0)
    policy_dense_panel<In, kRest, Relu, Step>(w + kFull * In * Width,
                                              scale ? scale + kFull * Width : scale,
                                              b + kFull * Width, x, y + kFull * Width);
}

#if EVADE_FMA_X86_DISPATCH
template <int In, int Out, bool Relu, int Width, typename T>
EVADE_FMA_X86_TARGET inline void policy_dense_panels_x86_fma(const T* w, const float* scale,
                                                             const float* b, const float* x,
                                                             float* y) noexcept {
  policy_dense_panels_with<In, Out, Relu, Width, PolicyFmaX86Step>(w, scale, b, x, y);
}
#endif

// The layer in the arithmetic A, panels of Width outputs, weights of type T (float, or int8_t
// with scales). With `fma` on x86-64 built without -mfma, a target("fma") copy runs when the CPU
// has FMA.
template <int In, int Out, bool Relu, PolicyArithmetic A, int Width, typename T>
inline void policy_dense_panels_of(const T* w, const float* scale, const float* b, const float* x,
                                   float* y) noexcept {
  if constexpr (A == PolicyArithmetic::kStrict) {
    policy_dense_panels_with<In, Out, Relu, Width, PolicyStrictStep>(w, scale, b, x, y);
  } else {
#if EVADE_FMA_X86_DISPATCH
    if (policy_cpu_has_fma()) {
      policy_dense_panels_x86_fma<In, Out, Relu, Width>(w, scale, b, x, y);
      return;
    }
#endif
    policy_dense_panels_with<In, Out, Relu, Width, PolicyFmaStep>(w, scale, b, x, y);
  }
}

// What generated code calls: float weights w [In * Out] in panel layout ...
template <int In, int Out, bool Relu, PolicyArithmetic A = PolicyArithmetic::kStrict,
          int Width = kPolicyPanelWidth>
inline void policy_dense_panels(const float* w, const float* b, const float* x, float* y) noexcept {
  policy_dense_panels_of<In, Out, Relu, A, Width>(w, static_cast<const float*>(nullptr), b, x, y);
}

// ... or int8 weights q [In * Out] in the same layout with scale[Out] (a quantized model).
template <int In, int Out, bool Relu, PolicyArithmetic A = PolicyArithmetic::kStrict,
          int Width = kPolicyPanelWidth>
inline void policy_dense_panels(const int8_t* q, const float* scale, const float* b, const float* x,
                                float* y) noexcept {
  policy_dense_panels_of<In, Out, Relu, A, Width>(q, scale, b, x, y);
}

// Position of W[j][i] (output j, input i) in a layer's panel layout of the given width.
constexpr long policy_panel_index(int in, int out, int i, int j,
                                  int panel_width = kPolicyPanelWidth) noexcept {
  const int panel = j / panel_width;
  const int first = panel * panel_width;
  const int width = out - first < panel_width ? out - first : panel_width;
  return static_cast<long>(first) * in + static_cast<long>(i) * width + (j - first);
}

}  // namespace evade
EVADE_STRICT_FP_END
