// The generator's --arithmetic and --panel-width (docs/arithmetic.md, docs/codegen.md): the
// generated text states and uses them, the weights are laid out in the chosen width, and the fma
// policy's golden outputs are the reference evaluator's in fma, not in strict. The bit-for-bit
// comparisons of the generated fma policies with the reference are in test_generated_policy.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "codegen_test_util.hpp"
#include "evade/codegen/generate.hpp"
#include "evade/codegen/golden.hpp"
#include "evade/runtime/float_bits.hpp"
#include "evade_shipped_policy_fma_golden.hpp"
#include "evade_shipped_policy_golden.hpp"

namespace {

const std::vector<std::string> kCommand = {
    "evade-codegen", "m.safetensors", "--name", "p", "--out", "d"};

evade::GeneratedSources generate(const evade::SafetensorsFile& file,
                                 const evade::CodegenVariant& variant) {
  return evade::generate_sources(file, "test", "m.safetensors", "p", kCommand, nullptr, "",
                                 variant);
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

TEST(CodegenFma, GeneratedTextStatesAndUsesTheArithmetic) {
  const evade::SafetensorsFile file = codegen_test::small_file("rich", true);
  const evade::GeneratedSources fma = generate(file, {evade::PolicyArithmetic::kFma, 16});
  const evade::GeneratedSources strict = generate(file, {});
  for (const std::string* text : {&fma.header, &fma.source, &fma.golden}) {
    EXPECT_TRUE(has(*text, "// Arithmetic     fma (docs/arithmetic.md)"));
    EXPECT_TRUE(has(*text, "// Weights        panels of 16 outputs"));
  }
  EXPECT_TRUE(has(fma.header,
                  "constexpr evade::PolicyArithmetic kArithmetic = "
                  "evade::PolicyArithmetic::kFma;"));
  EXPECT_TRUE(has(fma.source, "constexpr int kPanelWidth = 16;"));
  EXPECT_TRUE(has(fma.source, "static_assert(kArithmetic == evade::PolicyArithmetic::kFma"));
  EXPECT_TRUE(has(fma.source, "true, kArithmetic, kPanelWidth>(kLayer0Weights, kLayer0Bias"));
  EXPECT_TRUE(has(fma.source, "false, kArithmetic, kPanelWidth>(kMuWeights, kMuBias"));
  // The contraction guard stays: only the dense layers fuse, explicitly.
  EXPECT_TRUE(has(fma.source, "#include \"evade/runtime/strict_fp.hpp\"\nEVADE_STRICT_FP_FILE\n"));

  EXPECT_TRUE(has(strict.header, "evade::PolicyArithmetic::kStrict;"));
  EXPECT_TRUE(has(strict.source, "constexpr int kPanelWidth = 32;"));
  EXPECT_TRUE(has(strict.header, "// Arithmetic     docs/arithmetic.md: IEEE-754 binary32, every"));
  EXPECT_FALSE(has(strict.header, "// Weights        panels"));
  EXPECT_NE(fma.golden, strict.golden);
}

// Every weight literal of a width-16 layout is the model's value at its width-16 position.
TEST(CodegenFma, WeightsAreLaidOutInThePanelWidth) {
  const evade::PolicyModel model = evade::make_random_policy("paper", {40, 24}, 9, true);
  for (const int width : {1, 8, 16, 64}) {
    const evade::GeneratedSources g =
        generate(evade::policy_to_safetensors(model), {evade::PolicyArithmetic::kStrict, width});
    const auto expect_panels = [&](const std::string& name, const std::vector<float>& w, int out,
                                   int in) {
      const std::vector<float> values = codegen_test::float_array_literals(g.source, name);
      ASSERT_EQ(values.size(), w.size()) << name;
      for (int j = 0; j < out; ++j)
        for (int i = 0; i < in; ++i)
          ASSERT_EQ(
              evade::float_bits(
                  values[static_cast<size_t>(evade::policy_panel_index(in, out, i, j, width))]),
              evade::float_bits(w[static_cast<size_t>(j) * in + i]))
              << name << " W[" << j << "][" << i << "] width " << width;
    };
    expect_panels("kLayer0Weights", model.weights[0], 40, 20);
    expect_panels("kLayer1Weights", model.weights[1], 24, 40);
    expect_panels("kMuWeights", model.mu_w, 6, 24);
  }
}

TEST(CodegenFma, RefusesPanelWidthsOutOfRange) {
  const evade::SafetensorsFile file = codegen_test::small_file();
  for (const int width : {0, -1, evade::kPolicyMaxPanelWidth + 1})
    EXPECT_THROW(generate(file, {evade::PolicyArithmetic::kStrict, width}), evade::CodegenError)
        << width;
}

// The shipped model's golden vectors in fma: the same inputs, outputs of the fma reference, which
// differ from strict's in some bits (the arithmetic is not a no-op) and not by much.
TEST(CodegenFma, ShippedGoldenOutputsAreFmaNotStrict) {
  namespace f = evade_shipped_policy_fma::golden;
  namespace s = evade_shipped_policy::golden;
  static_assert(f::kNumPolicyCases == s::kNumPolicyCases, "same golden cases");
  // The same raw inputs; the network inputs taken from the step sequence differ (the rich
  // layout's previous action is the policy's own output), the others are the same.
  EXPECT_EQ(std::memcmp(f::kStepInputs, s::kStepInputs, sizeof f::kStepInputs), 0);
  EXPECT_EQ(std::memcmp(f::kPolicyObs[0], s::kPolicyObs[0], sizeof f::kPolicyObs[0]), 0);
  EXPECT_EQ(std::memcmp(f::kPolicyObs[10], s::kPolicyObs[10], sizeof f::kPolicyObs[10]), 0);
  int differ = 0, compared = 0;
  float max_diff = 0.0f;
  for (int c = 0; c < f::kNumPolicyCases; ++c)
    for (int j = 0; j < evade_shipped_policy_fma::kActDim; ++j, ++compared) {
      const float a = f::float_of(f::kPolicyAction[c][j]), b = s::float_of(s::kPolicyAction[c][j]);
      if (f::kPolicyAction[c][j] != s::kPolicyAction[c][j]) ++differ;
      if (a == a && b == b) max_diff = std::max(max_diff, std::fabs(a - b));
    }
  std::printf("shipped golden actions: %d of %d differ between fma and strict, max |diff| %.3g\n",
              differ, compared, static_cast<double>(max_diff));
  EXPECT_GT(differ, 10);
  EXPECT_LT(max_diff, 1e-4f);
}

}  // namespace
