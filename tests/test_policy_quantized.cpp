// Quantized policy model files (int8 weights with per-output-channel float scales,
// policy_model.hpp): quantize_policy, the file round trip, the reader's refusals (each naming the
// tensor and element) and `evade-model quantize` (exit 2 and no output on bad input).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/quantize_policy.hpp"
#include "evade/model_file/random_policy.hpp"
#include "evade/model_file/safetensors.hpp"
#include "evade/runtime/float_bits.hpp"
#include "evade/runtime/quantized_weight.hpp"
#include "model_file_refusal.hpp"

namespace {

using evade::ModelFileError;
using evade::PolicyModel;
using evade::QuantizedMatrix;
using evade::SafetensorsFile;
using evade::Tensor;

PolicyModel float_model() {
  return evade::make_random_policy("paper", {8, 4}, 3, true);
}

PolicyModel quantized_model() {
  return evade::quantize_policy(float_model());
}

Tensor* find_tensor(SafetensorsFile& file, const std::string& name) {
  for (Tensor& tensor : file.tensors)
    if (tensor.name == name) return &tensor;
  ADD_FAILURE() << "no tensor " << name;
  static Tensor none;
  return &none;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

// Applies edit to the file of quantized_model() and expects a refusal with every fragment.
void expect_refused(const std::function<void(SafetensorsFile&)>& edit,
                    std::initializer_list<std::string> fragments) {
  SafetensorsFile file = evade::policy_to_safetensors(quantized_model());
  edit(file);
  model_file_test::expect_policy_refused(file, "q.safetensors", fragments);
}

// Every effective weight is exactly float(q) * scale[row], and within half a step of the float one.
void expect_quantized_from(const QuantizedMatrix& q, const std::vector<float>& effective,
                           const std::vector<float>& original, int rows) {
  ASSERT_EQ(q.scale.size(), static_cast<size_t>(rows));
  ASSERT_EQ(q.q.size(), original.size());
  const size_t cols = original.size() / rows;
  for (size_t k = 0; k < original.size(); ++k) {
    const float scale = q.scale[k / cols];
    ASSERT_GE(q.q[k], -127);
    EXPECT_EQ(evade::float_bits(effective[k]),
              evade::float_bits(static_cast<float>(q.q[k]) * scale));
    EXPECT_LE(std::fabs(effective[k] - original[k]), 0.5001f * scale) << k;
  }
  for (int j = 0; j < rows; ++j) {  // the largest |w| of each row maps to +-127
    int largest = 0;
    for (size_t i = 0; i < cols; ++i) largest = std::max(largest, std::abs(int{q.q[j * cols + i]}));
    EXPECT_EQ(largest, 127) << "row " << j;
  }
}

TEST(QuantizePolicy, PerRowSymmetricInt8) {
  const PolicyModel model = float_model();
  const PolicyModel q = evade::quantize_policy(model);
  EXPECT_TRUE(q.quantized);
  ASSERT_EQ(q.quantized_hidden.size(), 2u);
  expect_quantized_from(q.quantized_hidden[0], q.weights[0], model.weights[0], 8);
  expect_quantized_from(q.quantized_hidden[1], q.weights[1], model.weights[1], 4);
  expect_quantized_from(q.quantized_mu, q.mu_w, model.mu_w, 6);
  EXPECT_FALSE(same_bits(q.weights[0], model.weights[0]));  // quantization changed them
  EXPECT_TRUE(same_bits(q.biases[0], model.biases[0]));
  EXPECT_TRUE(same_bits(q.log_std_w, model.log_std_w));
  EXPECT_TRUE(same_bits(q.obs_var, model.obs_var));
  EXPECT_THROW(evade::quantize_policy(q), std::invalid_argument);  // already quantized
}

TEST(QuantizePolicy, ARowOfZerosGetsScaleOne) {
  PolicyModel model = float_model();
  for (int i = 0; i < 20; ++i) model.weights[0][2 * 20 + i] = 0.0f;
  const PolicyModel q = evade::quantize_policy(model);
  EXPECT_EQ(q.quantized_hidden[0].scale[2], 1.0f);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(q.quantized_hidden[0].q[2 * 20 + i], 0);
}

TEST(QuantizedModelFile, RoundTripsThroughAFile) {
  const PolicyModel q = quantized_model();
  const SafetensorsFile file = evade::policy_to_safetensors(q);
  ASSERT_NE(file.find("latent_pi.0.weight_scale"), nullptr);
  EXPECT_EQ(file.find("latent_pi.0.weight")->stored_dtype, "I8");
  EXPECT_EQ(file.find("mu.weight")->stored_dtype, "I8");
  EXPECT_EQ(file.find("log_std.weight")->stored_dtype, "F32");
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const std::string image(bytes.begin(), bytes.end());
  EXPECT_NE(image.find(R"("latent_pi.0.weight":{"dtype":"I8","shape":[8,20])"), std::string::npos);
  const PolicyModel back = evade::policy_from_safetensors(
      evade::parse_safetensors(bytes.data(), bytes.size(), "q"), "q");
  EXPECT_TRUE(back.quantized);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back.quantized_hidden[k].q, q.quantized_hidden[k].q);
    EXPECT_TRUE(same_bits(back.quantized_hidden[k].scale, q.quantized_hidden[k].scale));
    EXPECT_TRUE(same_bits(back.weights[k], q.weights[k]));
  }
  EXPECT_EQ(back.quantized_mu.q, q.quantized_mu.q);
  EXPECT_TRUE(same_bits(back.mu_w, q.mu_w));
  EXPECT_FALSE(back.content_hash.empty());
  // The int8 weights take one byte each: 160 + 32 + 24 of them.
  const SafetensorsFile float_file = evade::policy_to_safetensors(float_model());
  const std::vector<uint8_t> float_bytes = evade::serialize_safetensors(float_file);
  EXPECT_LT(bytes.size(), float_bytes.size());
}

TEST(QuantizedModelFile, WriterRefusesFloatWeightsThatAreNotTheProducts) {
  PolicyModel q = quantized_model();
  q.weights[1][5] = std::nextafter(q.weights[1][5], 10.0f);
  try {
    evade::policy_to_safetensors(q);
    ADD_FAILURE() << "accepted";
  } catch (const ModelFileError& error) {
    EXPECT_NE(std::string(error.what()).find("weights[1]"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("element 5"), std::string::npos) << error.what();
  }
  q = quantized_model();
  q.quantized_mu.scale.pop_back();
  EXPECT_THROW(evade::policy_to_safetensors(q), ModelFileError);
}

void set_value(SafetensorsFile& f, const std::string& name, size_t index, float value) {
  find_tensor(f, name)->values.at(index) = value;
}

TEST(QuantizedModelFile, RefusesBadScales) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const auto& [value, text] : std::vector<std::pair<float, std::string>>{
           {0.0f, "is 0;"}, {-0.01f, "is -0.01"}, {nan, "is NaN"}, {inf, "is +Inf"}})
    expect_refused(
        [value = value](SafetensorsFile& f) { set_value(f, "latent_pi.0.weight_scale", 3, value); },
        {"tensor 'latent_pi.0.weight_scale'[3]", text, "finite and > 0"});
  expect_refused([](SafetensorsFile& f) { set_value(f, "mu.weight_scale", 5, -0.0f); },
                 {"tensor 'mu.weight_scale'[5]", "finite and > 0"});
  // Finite, but 127 * scale is not.
  expect_refused([](SafetensorsFile& f) { set_value(f, "latent_pi.2.weight_scale", 1, 3e37f); },
                 {"tensor 'latent_pi.2.weight_scale'[1]", "overflows float"});
}

TEST(QuantizedModelFile, RefusesOutOfRangeInt8) {
  expect_refused([](SafetensorsFile& f) { set_value(f, "latent_pi.0.weight", 2 * 20 + 5, -128); },
                 {"tensor 'latent_pi.0.weight'[2][5]", "is -128", "[-127, 127]"});
  // Only a file assembled in memory can hold a non-integer in an I8 tensor.
  expect_refused([](SafetensorsFile& f) { set_value(f, "mu.weight", 0, 0.5f); },
                 {"tensor 'mu.weight'[0][0]", "is 0.5"});
}

TEST(QuantizedModelFile, RefusesShapesAndDtypesThatDisagree) {
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* s = find_tensor(f, "latent_pi.2.weight_scale");
        s->shape = {3};
        s->values.resize(3);
      },
      {"tensor 'latent_pi.2.weight_scale'", "[3]", "expected [4]",
       "one scale per output row of latent_pi.2.weight"});
  expect_refused(
      [](SafetensorsFile& f) {
        for (size_t i = 0; i < f.tensors.size(); ++i)
          if (f.tensors[i].name == "mu.weight_scale") f.tensors.erase(f.tensors.begin() + i);
      },
      {"tensor 'mu.weight_scale'", "missing", "'mu.weight'"});
  // A scale beside float weights, and float weights in an otherwise quantized model.
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* w = find_tensor(f, "mu.weight");
        w->stored_dtype = "F32";
      },
      {"tensor 'mu.weight_scale'", "'mu.weight' is F32, not I8"});
  expect_refused(
      [](SafetensorsFile& f) {
        find_tensor(f, "mu.weight")->stored_dtype = "F32";
        for (size_t i = 0; i < f.tensors.size(); ++i)
          if (f.tensors[i].name == "mu.weight_scale") f.tensors.erase(f.tensors.begin() + i);
      },
      {"tensor 'mu.weight'", "is float", "'latent_pi.0.weight' is I8", "every latent_pi"});
  // I8 anywhere else.
  expect_refused(
      [](SafetensorsFile& f) { find_tensor(f, "latent_pi.0.bias")->stored_dtype = "I8"; },
      {"tensor 'latent_pi.0.bias'", "is I8", "only latent_pi.*.weight and mu.weight"});
  expect_refused([](SafetensorsFile& f) { find_tensor(f, "log_std.weight")->stored_dtype = "I8"; },
                 {"tensor 'log_std.weight'", "is I8"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* s = find_tensor(f, "latent_pi.0.weight_scale");
        for (float& v : s->values) v = 1.0f;
        s->stored_dtype = "I8";
      },
      {"tensor 'latent_pi.0.weight_scale'", "is I8; scales are float"});
}

TEST(QuantizedModelFile, SerializedInt8RefusedAtMinus128ButParsed) {
  // -128 is a valid I8 byte: the container reads it, the policy reader refuses it.
  SafetensorsFile file = evade::policy_to_safetensors(quantized_model());
  set_value(file, "latent_pi.0.weight", 7, -128.0f);
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const SafetensorsFile parsed = evade::parse_safetensors(bytes.data(), bytes.size(), "q");
  EXPECT_EQ(parsed.find("latent_pi.0.weight")->values[7], -128.0f);
  try {
    evade::policy_from_safetensors(parsed, "q");
    ADD_FAILURE() << "accepted";
  } catch (const ModelFileError& error) {
    EXPECT_EQ(error.field(), "tensor 'latent_pi.0.weight'[0][7]");
    EXPECT_TRUE(error.has_byte_offset());
    EXPECT_EQ(bytes.at(error.byte_offset()), 0x80u);
  }
  // An I8 tensor built in memory must hold integers in [-128, 127] to be written.
  set_value(file, "latent_pi.0.weight", 7, 200.0f);
  EXPECT_THROW(evade::serialize_safetensors(file), ModelFileError);
}

// --- evade-model quantize ---

struct RunResult {
  int status;
  std::string output;
};

RunResult run_tool(const std::string& arguments, const std::string& log) {
  const std::string command =
      std::string(EVADE_BIN_DIR) + "/evade-model " + arguments + " > " + log + " 2>&1";
  const int raw = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

bool exists(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class QuantizeTool : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = ::testing::TempDir() + "evade_quantize_XXXXXX";
    dir_ = ::mkdtemp(pattern.data());
  }
  void TearDown() override {
    for (const char* name :
         {"f.safetensors", "q.safetensors", "bad.safetensors", "log.txt", "out.safetensors"})
      ::unlink((dir_ + "/" + name).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string path(const char* name) const { return dir_ + "/" + name; }
  std::string dir_;
};

TEST_F(QuantizeTool, QuantizesAFloatModel) {
  evade::write_policy_model_atomic(path("f.safetensors"), float_model());
  RunResult result =
      run_tool("quantize " + path("f.safetensors") + " " + path("q.safetensors"), path("log.txt"));
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("int8 weights: 216 bytes, 18 float scales"), std::string::npos)
      << result.output;
  const PolicyModel q = evade::read_policy_model(path("q.safetensors"));
  const PolicyModel expected = quantized_model();
  EXPECT_TRUE(q.quantized);
  EXPECT_EQ(q.quantized_hidden[0].q, expected.quantized_hidden[0].q);
  EXPECT_TRUE(same_bits(q.mu_w, expected.mu_w));
  result = run_tool("info " + path("q.safetensors"), path("log.txt"));
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("int8, one float scale per output"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("latent_pi.0.weight_scale"), std::string::npos) << result.output;
}

TEST_F(QuantizeTool, BadInputExits2AndWritesNothing) {
  // A quantized input: refused.
  evade::write_policy_model_atomic(path("q.safetensors"), quantized_model());
  RunResult result = run_tool("quantize " + path("q.safetensors") + " " + path("out.safetensors"),
                              path("log.txt"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("evade-model quantize: error: "), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("already quantized"), std::string::npos) << result.output;
  EXPECT_FALSE(exists(path("out.safetensors")));

  // A quantized file with a zero scale (as info or any reader would see it).
  SafetensorsFile file = evade::policy_to_safetensors(quantized_model());
  set_value(file, "latent_pi.0.weight_scale", 3, 0.0f);
  file.metadata.erase(evade::policy_key::kContentHash);
  evade::write_safetensors_atomic(path("bad.safetensors"), file);
  result = run_tool("quantize " + path("bad.safetensors") + " " + path("out.safetensors"),
                    path("log.txt"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("tensor 'latent_pi.0.weight_scale'[3]: is 0;"), std::string::npos)
      << result.output;
  EXPECT_FALSE(exists(path("out.safetensors")));
  result = run_tool("info " + path("bad.safetensors"), path("log.txt"));
  EXPECT_EQ(result.status, 2) << result.output;

  // A missing input, and an OUT that exists stays as it was.
  {
    std::ofstream out(path("out.safetensors"));
    out << "previous";
  }
  result = run_tool("quantize " + path("absent.safetensors") + " " + path("out.safetensors"),
                    path("log.txt"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_EQ(read_bytes(path("out.safetensors")), "previous");
  // An OUT in a directory that does not exist.
  evade::write_policy_model_atomic(path("f.safetensors"), float_model());
  result = run_tool("quantize " + path("f.safetensors") + " " + dir_ + "/no/such/dir.safetensors",
                    path("log.txt"));
  EXPECT_EQ(result.status, 2) << result.output;
  // Missing arguments: CLI11's usage error.
  result = run_tool("quantize " + path("f.safetensors"), path("log.txt"));
  EXPECT_NE(result.status, 0) << result.output;
}

}  // namespace
