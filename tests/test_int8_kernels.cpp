// The int8 panel kernels (policy_kernels.hpp, quantized_weight.hpp): a layer of int8 weights with
// per-output scales gives exactly the bits of the reference's input-major layer over the
// dequantized weights float(q) * scale[j], in both arithmetics and for widths that leave partial
// panels; and the dequantized product is rounded once, not fused into the multiply-add.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "evade/runtime/policy_kernels.hpp"
#include "evade/runtime/quantized_weight.hpp"

namespace {

template <int In, int Out, int Width, evade::PolicyArithmetic A>
void expect_int8_layer_matches_reference(std::mt19937& rng) {
  std::uniform_int_distribution<int> q_dist(-127, 127);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<int8_t> q(static_cast<size_t>(In) * Out);  // W[j][i] at q[j * In + i]
  std::vector<float> scale(Out), b(Out), x(In);
  for (int8_t& v : q) v = static_cast<int8_t>(q_dist(rng));
  for (float& s : scale) s = 0.01f * (1.0f + u(rng));
  for (float& v : b) v = u(rng);
  for (float& v : x) v = 3.0f * u(rng);
  std::vector<float> wt(q.size());  // dequantized, input-major
  std::vector<int8_t> panels(q.size());
  for (int j = 0; j < Out; ++j)
    for (int i = 0; i < In; ++i) {
      const int8_t value = q[static_cast<size_t>(j) * In + i];
      wt[static_cast<size_t>(i) * Out + j] = evade::policy_dequantize(value, scale[j]);
      panels[static_cast<size_t>(evade::policy_panel_index(In, Out, i, j, Width))] = value;
    }
  std::vector<float> ref(Out), got(Out);
  evade::policy_dense_input_major(In, Out, wt.data(), b.data(), x.data(), ref.data(), true, A);
  evade::policy_dense_panels<In, Out, true, A, Width>(panels.data(), scale.data(), b.data(),
                                                      x.data(), got.data());
  EXPECT_EQ(std::memcmp(ref.data(), got.data(), sizeof(float) * Out), 0)
      << In << " x " << Out << " width " << Width << " " << evade::policy_arithmetic_name(A);
}

TEST(Int8Kernels, PanelsMatchTheReferenceOnDequantizedWeights) {
  std::mt19937 rng(21);
  for (int repeat = 0; repeat < 20; ++repeat) {
    expect_int8_layer_matches_reference<32, 40, 16, evade::PolicyArithmetic::kStrict>(rng);
    expect_int8_layer_matches_reference<32, 40, 16, evade::PolicyArithmetic::kFma>(rng);
    expect_int8_layer_matches_reference<40, 24, 32, evade::PolicyArithmetic::kStrict>(rng);
    expect_int8_layer_matches_reference<40, 24, 32, evade::PolicyArithmetic::kFma>(rng);
    expect_int8_layer_matches_reference<7, 6, 1, evade::PolicyArithmetic::kStrict>(rng);
    expect_int8_layer_matches_reference<64, 128, 128, evade::PolicyArithmetic::kFma>(rng);
  }
}

// float(q) * scale is one rounded multiply: 3 * (1 + 2^-23) = 3 + 3 * 2^-23 rounds to
// 3 + 2^-21 (ties to even), not 3 + 3 * 2^-23.
TEST(Int8Kernels, DequantizeRoundsTheProductOnce) {
  const float scale = 1.0f + 0x1p-23f;
  EXPECT_EQ(evade::policy_dequantize(3, scale), 3.0f + 0x1p-21f);
  EXPECT_EQ(evade::policy_dequantize(-127, 0.5f), -63.5f);
  EXPECT_EQ(evade::policy_dequantize(0, 1e30f), 0.0f);
}

}  // namespace
