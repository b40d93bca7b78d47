// The policy network's kernels in the canonical arithmetic (docs/arithmetic.md), in two forms that
// give identical bits: runtime-size loops for the reference evaluator (policy_eval.hpp) and
// fixed-size panel loops for generated code. Heap-free; the caller owns every buffer.
//
// Dense layer: y[j] = b[j] + W[j][0] x[0] + W[j][1] x[1] + ... summed left to right, every + and *
// rounded separately. Both forms keep that order per output and differ only in which outputs
// they update together:
//  * input-major weights wt[i][j] = W[j][i] ([in][out]): y += wt[i] * x[i] for i = 0, 1, ...
//    (outputs are independent, so compilers vectorise across j without reassociating);
//  * panels: the outputs split into blocks of kPolicyPanelWidth (the last may be narrower), each
//    block's weights stored input-major and contiguous, [in][width]. A block's accumulators stay
//    in registers for the whole input loop and the weights stream from memory in order.
#pragma once

#include "evade/runtime/strict_fp.hpp"

// Generated code puts each layer in a function of its own, marked EVADE_NOINLINE: with several
// layers inlined into one function GCC keeps the panel accumulators in memory instead of
// registers (measured: 1.8x slower with AVX-512).
#if defined(__GNUC__)
#define EVADE_NOINLINE __attribute__((noinline))
#else
#define EVADE_NOINLINE
#endif

EVADE_STRICT_FP_BEGIN
namespace evade {

// Outputs per panel: 8 SSE registers of accumulators (x86-64 baseline has 16), 2 AVX-512 ones.
constexpr int kPolicyPanelWidth = 32;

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

// Runtime-size dense layer over input-major weights wt [in][out]; y must not alias x.
inline void policy_dense_input_major(int in, int out, const float* wt, const float* b,
                                     const float* x, float* y, bool relu) noexcept {
  for (int j = 0; j < out; ++j) y[j] = b[j];
  for (int i = 0; i < in; ++i) {
    const float xi = x[i];
    const float* w = wt + i * out;
    for (int j = 0; j < out; ++j) y[j] = y[j] + w[j] * xi;
  }
  if (relu)
    for (int j = 0; j < out; ++j) y[j] = policy_relu(y[j]);
}

// One panel: Width outputs, weights wp [In][Width].
template <int In, int Width, bool Relu>
inline void policy_dense_panel(const float* wp, const float* b, const float* x, float* y) noexcept {
  float acc[Width];
  for (int j = 0; j < Width; ++j) acc[j] = b[j];
  for (int i = 0; i < In; ++i) {
    const float xi = x[i];
    const float* w = wp + i * Width;
    for (int j = 0; j < Width; ++j) acc[j] = acc[j] + w[j] * xi;
  }
  for (int j = 0; j < Width; ++j) y[j] = Relu ? policy_relu(acc[j]) : acc[j];
}

// A whole layer in panel layout: panel p holds outputs [p * kPolicyPanelWidth, ...) as
// [In][width] floats, panels one after the other (policy_panel_index gives the position).
template <int In, int Out, bool Relu>
inline void policy_dense_panels(const float* w, const float* b, const float* x, float* y) noexcept {
  constexpr int kFull = Out / kPolicyPanelWidth;
  constexpr int kRest = Out % kPolicyPanelWidth;
  for (int p = 0; p < kFull; ++p)
    policy_dense_panel<In, kPolicyPanelWidth, Relu>(
        w + p * In * kPolicyPanelWidth, b + p * kPolicyPanelWidth, x, y + p * kPolicyPanelWidth);
  if constexpr (kRest > 0)
    policy_dense_panel<In, kRest, Relu>(w + kFull * In * kPolicyPanelWidth,
                                        b + kFull * kPolicyPanelWidth, x,
                                        y + kFull * kPolicyPanelWidth);
}

// Position of W[j][i] (output j, input i) in a layer's panel layout.
constexpr long policy_panel_index(int in, int out, int i, int j) noexcept {
  const int panel = j / kPolicyPanelWidth;
  const int first = panel * kPolicyPanelWidth;
  const int width = out - first < kPolicyPanelWidth ? out - first : kPolicyPanelWidth;
  return static_cast<long>(first) * in + static_cast<long>(i) * width + (j - first);
}

}  // namespace evade
EVADE_STRICT_FP_END
