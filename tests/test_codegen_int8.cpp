// Code generation of a quantized model (int8 weights, per-output scales; docs/arithmetic.md "int8
// weights"): the generated text states it and stores int8 tables plus scales in the panel layout,
// the shipped int8 policy's tables fit 200 KiB, and its outputs are the reference evaluator's on
// the dequantized weights, not the float model's. The bit-for-bit comparisons of the generated
// int8 policies with the reference are in test_generated_policy.cpp.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "codegen_test_util.hpp"
#include "evade/codegen/generate.hpp"
#include "evade/codegen/generated_tables.hpp"
#include "evade/model_file/quantize_policy.hpp"
#include "evade/runtime/float_bits.hpp"
#include "evade_shipped_policy_golden.hpp"
#include "evade_shipped_policy_int8_golden.hpp"

namespace {

const std::vector<std::string> kCommand = {
    "evade-codegen", "m.safetensors", "--name", "p", "--out", "d"};

evade::GeneratedSources generate(const evade::SafetensorsFile& file,
                                 const evade::CodegenVariant& variant = {}) {
  return evade::generate_sources(file, "test", "m.safetensors", "p", kCommand, nullptr, "",
                                 variant);
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

TEST(CodegenInt8, GeneratedTextStatesAndUsesInt8Weights) {
  const evade::PolicyModel model =
      evade::quantize_policy(evade::make_random_policy("rich", {8, 4}, 3, true));
  const evade::GeneratedSources g = generate(evade::policy_to_safetensors(model));
  for (const std::string* text : {&g.header, &g.source, &g.golden}) {
    EXPECT_TRUE(has(*text, "// Quantized      int8 weights, one float scale per output"));
    // 32 * 8 + 8 * 4 + 4 * 6 int8 weights, 4 * (8 + 4 + 6) bytes of scales.
    EXPECT_TRUE(has(*text, "312 bytes of int8 weights, 72 bytes of scales")) << *text;
  }
  EXPECT_TRUE(has(g.header, "constexpr bool kInt8Weights = true;"));
  EXPECT_TRUE(has(g.source, "alignas(64) static const int8_t kLayer0Weights[kObsDim * kHidden0]"));
  EXPECT_TRUE(has(g.source, "static const float kLayer0Scale[kHidden0]"));
  EXPECT_TRUE(has(g.source, "kPanelWidth>(kLayer0Weights, kLayer0Scale, kLayer0Bias, x, y);"));
  EXPECT_TRUE(has(g.source, "kPanelWidth>(kMuWeights, kMuScale, kMuBias, x, y);"));
  EXPECT_FALSE(has(g.source, "static const float kLayer1Weights"));
  // A float model's files say nothing of it.
  const evade::GeneratedSources f =
      generate(evade::policy_to_safetensors(evade::make_random_policy("rich", {8, 4}, 3, true)));
  EXPECT_FALSE(has(f.header, "Quantized"));
  EXPECT_FALSE(has(f.header, "kInt8Weights"));
  EXPECT_FALSE(has(f.source, "int8_t"));
}

// Every int8 literal is q[j][i] at its panel position, every scale literal scale[j], for widths
// that leave partial panels.
TEST(CodegenInt8, TablesHoldQAndScalesInThePanelLayout) {
  const evade::PolicyModel model =
      evade::quantize_policy(evade::make_random_policy("paper", {40, 24}, 9, true));
  for (const int width : {1, 16, 32}) {
    const evade::GeneratedSources g =
        generate(evade::policy_to_safetensors(model), {evade::PolicyArithmetic::kStrict, width});
    const auto expect_layer = [&](const std::string& name, const evade::QuantizedMatrix& q, int out,
                                  int in) {
      const std::vector<int> values = evade::generated_int8_table(g.source, name + "Weights");
      ASSERT_EQ(values.size(), q.q.size()) << name;
      for (int j = 0; j < out; ++j)
        for (int i = 0; i < in; ++i)
          ASSERT_EQ(values[static_cast<size_t>(evade::policy_panel_index(in, out, i, j, width))],
                    q.q[static_cast<size_t>(j) * in + i])
              << name << " q[" << j << "][" << i << "] width " << width;
      const std::vector<float> scales =
          codegen_test::float_array_literals(g.source, name + "Scale");
      ASSERT_EQ(scales.size(), q.scale.size());
      for (size_t j = 0; j < scales.size(); ++j)
        EXPECT_EQ(evade::float_bits(scales[j]), evade::float_bits(q.scale[j]));
    };
    expect_layer("kLayer0", model.quantized_hidden[0], 40, 20);
    expect_layer("kLayer1", model.quantized_hidden[1], 24, 40);
    expect_layer("kMu", model.quantized_mu, 6, 24);
  }
}

// The shipped int8 policy: at most 200 KiB of weight data (int8 tables, scales and biases), and
// its golden actions are not the float policy's (the quantization is real).
TEST(CodegenInt8, ShippedInt8PolicyIsSmallAndDiffersFromTheFloatOne) {
  const std::string source = codegen_test::read_text(std::string(EVADE_SHIPPED_POLICY_INT8_DIR) +
                                                     "/evade_shipped_policy_int8.cpp");
  size_t bytes = 0;
  for (const char* layer : {"kLayer0", "kLayer1", "kMu"}) {
    const size_t q = evade::generated_int8_table(source, std::string(layer) + "Weights").size();
    const size_t scales =
        codegen_test::float_array_literals(source, std::string(layer) + "Scale").size();
    const size_t bias =
        codegen_test::float_array_literals(source, std::string(layer) + "Bias").size();
    EXPECT_GT(q, 0u) << layer;
    EXPECT_EQ(scales, bias) << layer;
    bytes += q + 4 * (scales + bias);
  }
  EXPECT_EQ(bytes, 32u * 512 + 512 * 256 + 256 * 6 + 8 * (512 + 256 + 6));
  EXPECT_LE(bytes, 200u * 1024);

  namespace fp = evade_shipped_policy::golden;
  namespace q8 = evade_shipped_policy_int8::golden;
  ASSERT_EQ(fp::kNumPolicyCases, q8::kNumPolicyCases);
  // Most golden cases are the same observations for both (a few come from each model's own
  // controller sequence); on those the actions must differ.
  constexpr int kActDim = evade_shipped_policy_int8::kActDim;
  int same_obs = 0, differ = 0;
  for (int c = 0; c < q8::kNumPolicyCases; ++c) {
    if (std::memcmp(fp::kPolicyObs[c], q8::kPolicyObs[c], sizeof fp::kPolicyObs[c]) != 0) continue;
    ++same_obs;
    for (int j = 0; j < kActDim; ++j) differ += fp::kPolicyAction[c][j] != q8::kPolicyAction[c][j];
  }
  EXPECT_GT(same_obs, q8::kNumPolicyCases / 2);
  EXPECT_GT(differ, same_obs * kActDim / 2) << differ << " of " << same_obs * kActDim;
}

// evade-codegen on a quantized file the reader refuses: exit 2, the field named, no file written.
TEST(CodegenInt8, CliRefusesBadQuantizedFiles) {
  codegen_test::ScratchDir dir;
  const std::string tool = std::string(EVADE_BIN_DIR) + "/evade-codegen";
  const evade::PolicyModel model =
      evade::quantize_policy(evade::make_random_policy("paper", {8, 4}, 3, true));
  const auto refused = [&](const std::string& tensor, size_t index, float value,
                           const std::string& expected) {
    evade::SafetensorsFile file = evade::policy_to_safetensors(model);
    file.metadata.erase("content_hash");
    for (evade::Tensor& t : file.tensors)
      if (t.name == tensor) t.values.at(index) = value;
    const std::string path = dir.file("bad.safetensors");
    codegen_test::write_bytes(path, codegen_test::bytes_of(file));
    std::filesystem::create_directories(dir.file("out"));
    const codegen_test::RunResult r = codegen_test::run(
        tool + " " + path + " --name p --out " + dir.file("out"), dir.file("log.txt"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("evade-codegen: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_TRUE(dir.entries("out").empty());
  };
  refused("latent_pi.0.weight_scale", 3, 0.0f, "tensor 'latent_pi.0.weight_scale'[3]: is 0;");
  refused("mu.weight_scale", 1, -1.0f, "tensor 'mu.weight_scale'[1]: is -1;");
  refused("latent_pi.2.weight_scale", 0, std::numeric_limits<float>::quiet_NaN(),
          "tensor 'latent_pi.2.weight_scale'[0]: is NaN;");
  refused("latent_pi.0.weight", 5, -128.0f, "tensor 'latent_pi.0.weight'[0][5]: is -128;");
}

}  // namespace
