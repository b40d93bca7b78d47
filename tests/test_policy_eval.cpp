// The canonical arithmetic of the reference evaluator and the kernels (runtime only): exact
// results where the order of operations matters, the two dense layouts agree bit for bit, and
// normalisation / non-finite input rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "evade/runtime/policy_eval.hpp"
#include "evade/runtime/policy_kernels.hpp"

namespace {

uint32_t bits(float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

// Panel layout of an input-major [in][out] matrix, via policy_panel_index.
std::vector<float> to_panels(const std::vector<float>& wt, int in, int out) {
  std::vector<float> p(wt.size());
  for (int i = 0; i < in; ++i)
    for (int j = 0; j < out; ++j)
      p[static_cast<size_t>(evade::policy_panel_index(in, out, i, j))] =
          wt[static_cast<size_t>(i) * out + j];
  return p;
}

TEST(PolicyKernels, SumsLeftToRight) {
  // b + w0 x0 + w1 x1 with b = 1, both products 2^-24: left to right each addition is a tie that
  // rounds to even (1); summing the products first would give 1 + 2^-23.
  const float wt[2] = {0x1p-24f, 0x1p-24f};  // [in = 2][out = 1]
  const float b[1] = {1.0f};
  const float x[2] = {1.0f, 1.0f};
  float y[1];
  evade::policy_dense_input_major(2, 1, wt, b, x, y, false);
  EXPECT_EQ(y[0], 1.0f);
  evade::policy_dense_panels<2, 1, false>(wt, b, x, y);
  EXPECT_EQ(y[0], 1.0f);
}

TEST(PolicyKernels, ProductIsRoundedBeforeTheAdd) {
  // (1 + 2^-12)^2 = 1 + 2^-11 + 2^-24 rounds (tie to even) to 1 + 2^-11; adding the bias
  // -(1 + 2^-11) then gives exactly 0. A fused multiply-add would give 2^-24.
  const float w = 1.0f + 0x1p-12f;
  const float wt[1] = {w};
  const float b[1] = {-(1.0f + 0x1p-11f)};
  const float x[1] = {w};
  float y[1] = {1.0f};
  evade::policy_dense_input_major(1, 1, wt, b, x, y, false);
  EXPECT_EQ(bits(y[0]), bits(0.0f));
  evade::policy_dense_panels<1, 1, false>(wt, b, x, y);
  EXPECT_EQ(bits(y[0]), bits(0.0f));
}

TEST(PolicyKernels, ReluRules) {
  EXPECT_EQ(bits(evade::policy_relu(-0.0f)), bits(0.0f));
  EXPECT_EQ(evade::policy_relu(-3.0f), 0.0f);
  EXPECT_EQ(evade::policy_relu(2.5f), 2.5f);
  EXPECT_EQ(evade::policy_relu(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

// The same layer in input-major and panel layout, sizes with and without partial panels.
template <int In, int Out, bool Relu>
void expect_layouts_agree(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> wt(static_cast<size_t>(In) * Out), b(Out), x(In);
  for (float& v : wt) v = u(rng);
  for (float& v : b) v = u(rng);
  for (float& v : x) v = 3.0f * u(rng);
  const std::vector<float> panels = to_panels(wt, In, Out);
  std::vector<float> y_ref(Out), y_panel(Out);
  evade::policy_dense_input_major(In, Out, wt.data(), b.data(), x.data(), y_ref.data(), Relu);
  evade::policy_dense_panels<In, Out, Relu>(panels.data(), b.data(), x.data(), y_panel.data());
  EXPECT_EQ(std::memcmp(y_ref.data(), y_panel.data(), sizeof(float) * Out), 0)
      << In << " x " << Out;
}

TEST(PolicyKernels, PanelAndInputMajorGiveIdenticalBits) {
  std::mt19937 rng(5);
  for (int rep = 0; rep < 20; ++rep) {
    expect_layouts_agree<20, 512, true>(rng);
    expect_layouts_agree<512, 256, true>(rng);
    expect_layouts_agree<256, 6, false>(rng);
    expect_layouts_agree<37, 70, true>(rng);  // panels 32, 32, 6
    expect_layouts_agree<3, 31, false>(rng);
    expect_layouts_agree<1, 33, true>(rng);
  }
}

TEST(PolicyKernels, PanelIndexCoversEveryElementOnce) {
  const int in = 5, out = 70;
  std::vector<int> seen(static_cast<size_t>(in) * out, 0);
  for (int i = 0; i < in; ++i)
    for (int j = 0; j < out; ++j)
      ++seen[static_cast<size_t>(evade::policy_panel_index(in, out, i, j))];
  for (const int count : seen) EXPECT_EQ(count, 1);
  EXPECT_EQ(evade::policy_panel_index(in, out, 0, 32),
            32 * in);  // second panel starts after the first
  EXPECT_EQ(evade::policy_panel_index(in, out, 1, 65), 64 * in + 6 + 1);  // last panel is 6 wide
}

TEST(PolicyKernels, NormaliseClipsAndKeepsNaN) {
  EXPECT_EQ(evade::policy_normalise(5.0f, 1.0f, 0.5f, 10.0f), 2.0f);
  EXPECT_EQ(evade::policy_normalise(1e9f, 0.0f, 1.0f, 10.0f), 10.0f);
  EXPECT_EQ(evade::policy_normalise(-std::numeric_limits<float>::infinity(), 0.0f, 1.0f, 10.0f),
            -10.0f);
  EXPECT_TRUE(std::isnan(
      evade::policy_normalise(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f, 10.0f)));
  EXPECT_EQ(evade::policy_obs_inv_std(4.0f, 0.0), 0.5f);
  EXPECT_EQ(evade::policy_obs_inv_std(0.0f, 1e-8), static_cast<float>(1.0 / std::sqrt(1e-8)));
}

// A 20 -> 2 -> 6 network small enough to check by hand.
struct TinyPolicy {
  float w0t[20 * 2] = {};
  float b0[2] = {0.5f, -1.0f};
  float wmut[2 * 6] = {};
  float bmu[6] = {0.0f, 0.25f, -0.25f, 100.0f, -100.0f, 0.0f};
  float mean[20] = {};
  float inv_std[20] = {};
  evade::PolicyDenseView hidden[1];
  evade::PolicyView view{};

  TinyPolicy() {
    w0t[0 * 2 + 0] = 1.0f;    // h0 = relu(0.5 + z0)
    w0t[1 * 2 + 1] = 2.0f;    // h1 = relu(-1 + 2 z1)
    wmut[0 * 6 + 0] = 1.0f;   // mu0 = h0
    wmut[1 * 6 + 5] = -1.0f;  // mu5 = -h1
    for (float& s : inv_std) s = 1.0f;
    hidden[0] = {20, 2, w0t, b0};
    view.layout = evade::ObsLayout::kPaper;
    view.obs_dim = 20;
    view.act_dim = 6;
    view.num_hidden = 1;
    view.hidden = hidden;
    view.mu = {2, 6, wmut, bmu};
    view.obs_clip = 10.0f;
    view.action_scale = 2.0f;
  }
};

TEST(PolicyEval, TinyNetworkByHand) {
  TinyPolicy p;
  ASSERT_TRUE(evade::policy_view_consistent(p.view));
  std::vector<float> scratch(static_cast<size_t>(evade::policy_scratch_floats(p.view)));
  float obs[20] = {};
  obs[0] = 0.25f;
  obs[1] = 1.5f;
  float action[6];
  evade::policy_eval(p.view, obs, action, scratch.data());
  EXPECT_EQ(action[0], evade::det_tanh(0.75f));
  EXPECT_EQ(action[1], evade::det_tanh(0.25f));
  EXPECT_EQ(action[2], evade::det_tanh(-0.25f));
  EXPECT_EQ(action[3], 1.0f);
  EXPECT_EQ(action[4], -1.0f);
  EXPECT_EQ(action[5], evade::det_tanh(-2.0f));

  // With normalisation: mean 1 on obs[1] makes h1 = relu(-1 + 2 * 0.5) = 0.
  p.mean[1] = 1.0f;
  p.view.obs_mean = p.mean;
  p.view.obs_inv_std = p.inv_std;
  evade::policy_eval(p.view, obs, action, scratch.data());
  EXPECT_EQ(action[0], evade::det_tanh(0.75f));
  // mu5 = (0 + 0 * h0) + (-1) * (+0) = (+0) + (-0) = +0 in round to nearest.
  EXPECT_EQ(bits(action[5]), bits(0.0f));
}

TEST(PolicyEval, NonFiniteInputsGiveNaNActions) {
  TinyPolicy p;
  std::vector<float> scratch(static_cast<size_t>(evade::policy_scratch_floats(p.view)));
  float action[6];
  float obs[20] = {};
  obs[7] = std::numeric_limits<float>::quiet_NaN();  // an input that no weight even reads
  evade::policy_eval(p.view, obs, action, scratch.data());
  for (const float a : action) EXPECT_TRUE(std::isnan(a));
  obs[7] = std::numeric_limits<float>::infinity();
  evade::policy_eval(p.view, obs, action, scratch.data());
  for (const float a : action) EXPECT_TRUE(std::isnan(a));
  // With normalisation an infinite observation is clipped (as VecNormalize does): finite actions.
  p.view.obs_mean = p.mean;
  p.view.obs_inv_std = p.inv_std;
  evade::policy_eval(p.view, obs, action, scratch.data());
  for (const float a : action) EXPECT_TRUE(std::isfinite(a));
}

TEST(PolicyEval, ConsistencyCheckRefusesBadViews) {
  TinyPolicy p;
  evade::PolicyView v = p.view;
  v.obs_dim = 32;  // the rich layout is 32, but the first layer takes 20
  EXPECT_FALSE(evade::policy_view_consistent(v));
  v = p.view;
  v.layout = evade::ObsLayout::kRich;
  EXPECT_FALSE(evade::policy_view_consistent(v));
  v = p.view;
  v.mu.in = 3;
  EXPECT_FALSE(evade::policy_view_consistent(v));
  v = p.view;
  v.obs_mean = p.mean;  // mean without inv_std
  EXPECT_FALSE(evade::policy_view_consistent(v));
  v = p.view;
  v.num_hidden = 0;
  EXPECT_FALSE(evade::policy_view_consistent(v));
}

}  // namespace
