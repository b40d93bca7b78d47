// The policy model file: SB3 SAC actor tensors plus evade metadata. Round trips are bit exact;
// files that are corrupt or do not fit this build (layout, shapes, version, hash) are refused
// with the tensor or metadata key named.
#include <gtest/gtest.h>
#include <stdlib.h>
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

#include "evade/model_file/content_hash.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/random_policy.hpp"
#include "evade/model_file/safetensors.hpp"
#include "model_file_refusal.hpp"

namespace {

using evade::ModelFileError;
using evade::PolicyModel;
using evade::SafetensorsFile;
using evade::Tensor;
namespace key = evade::policy_key;

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

void expect_same_model(const PolicyModel& a, const PolicyModel& b) {
  EXPECT_EQ(a.layout_name, b.layout_name);
  EXPECT_EQ(a.obs_dim, b.obs_dim);
  EXPECT_EQ(a.act_dim, b.act_dim);
  EXPECT_EQ(a.hidden, b.hidden);
  ASSERT_EQ(a.weights.size(), b.weights.size());
  for (size_t k = 0; k < a.weights.size(); ++k) {
    EXPECT_TRUE(same_bits(a.weights[k], b.weights[k])) << "layer " << k;
    EXPECT_TRUE(same_bits(a.biases[k], b.biases[k])) << "layer " << k;
  }
  EXPECT_TRUE(same_bits(a.mu_w, b.mu_w));
  EXPECT_TRUE(same_bits(a.mu_b, b.mu_b));
  EXPECT_TRUE(same_bits(a.log_std_w, b.log_std_w));
  EXPECT_TRUE(same_bits(a.log_std_b, b.log_std_b));
  EXPECT_EQ(a.has_obs_norm, b.has_obs_norm);
  EXPECT_TRUE(same_bits(a.obs_mean, b.obs_mean));
  EXPECT_TRUE(same_bits(a.obs_var, b.obs_var));
  EXPECT_EQ(a.obs_norm_eps, b.obs_norm_eps);
  EXPECT_EQ(a.obs_clip, b.obs_clip);
  EXPECT_EQ(a.action_scale, b.action_scale);
  EXPECT_EQ(a.activation, b.activation);
  EXPECT_EQ(a.format_version, b.format_version);
  EXPECT_EQ(a.benchmark_version, b.benchmark_version);
  EXPECT_EQ(a.training_config_json, b.training_config_json);
  EXPECT_EQ(a.git_commit, b.git_commit);
}

PolicyModel small_model(bool obs_norm = true) {
  return evade::make_random_policy("paper", {8, 4}, 1, obs_norm);
}

Tensor* find_tensor(SafetensorsFile& file, const std::string& name) {
  for (Tensor& tensor : file.tensors)
    if (tensor.name == name) return &tensor;
  ADD_FAILURE() << "no tensor " << name;
  static Tensor none;
  return &none;
}

// Applies edit to the file of small_model() and expects the result to be refused with every
// fragment in the message.
ModelFileError expect_refused(const std::function<void(SafetensorsFile&)>& edit,
                              std::initializer_list<std::string> fragments, bool obs_norm = true) {
  SafetensorsFile file = evade::policy_to_safetensors(small_model(obs_norm));
  edit(file);
  return model_file_test::expect_policy_refused(file, "policy.safetensors", fragments);
}

// A fresh directory removed at the end of the test (files are removed by the tests).
class TempDir {
 public:
  TempDir() {
    std::string pattern = ::testing::TempDir() + "evade_policy_XXXXXX";
    path_ = ::mkdtemp(pattern.data());
  }
  ~TempDir() { ::rmdir(path_.c_str()); }
  std::string file(const std::string& name) {
    files_.push_back(path_ + "/" + name);
    return files_.back();
  }
  void remove_files() {
    for (const std::string& f : files_) ::unlink(f.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> files_;
};

TEST(PolicyModel, RoundTripsBitExactlyThroughAFile) {
  TempDir dir;
  PolicyModel model = evade::make_random_policy("paper", {16, 8}, 7, true);
  model.git_commit = "0123456789abcdef0123456789abcdef01234567";
  model.training_config_json = R"({"algo":"sac","lr":0.0003,"net":{"pi":[16,8]}})";
  const std::string path = dir.file("policy.safetensors");
  evade::write_policy_model_atomic(path, model);
  const PolicyModel loaded = evade::read_policy_model(path);
  expect_same_model(loaded, model);
  EXPECT_EQ(loaded.content_hash,
            evade::tensor_content_hash(evade::policy_to_safetensors(model).tensors));
  for (const auto* values : {&loaded.mu_w, &loaded.obs_var, &loaded.weights[1]})
    for (const float value : *values) EXPECT_TRUE(std::isfinite(value));
  dir.remove_files();
}

TEST(PolicyModel, WritesEveryMetadataKey) {
  const SafetensorsFile file = evade::policy_to_safetensors(small_model());
  const std::map<std::string, std::string> expected_values = {
      {key::kFormat, "evade-policy"},
      {key::kFormatVersion, "1"},
      {key::kObsLayout, "paper"},
      {key::kObsDim, "20"},
      {key::kActDim, "6"},
      {key::kActionScale, "3.141592653589793"},
      {key::kActivation, "relu"},
      {key::kBenchmarkVersion, std::to_string(evade::spec::kBenchmarkVersion)},
      {key::kGitCommit, ""},
      {key::kObsNormEps, "1e-08"},
      {key::kObsClip, "10"},
  };
  for (const auto& [name, value] : expected_values) {
    ASSERT_TRUE(file.metadata.count(name)) << name;
    EXPECT_EQ(file.metadata.at(name), value) << name;
  }
  EXPECT_EQ(file.metadata.size(), 13u);
  EXPECT_EQ(file.metadata.at(key::kTrainingConfig),
            R"({"generator":"make_random_policy","hidden":[8,4],"obs_norm":true,"seed":1})");
  // The hash covers exactly the data region the writer produces.
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const std::vector<uint8_t> data = evade::serialize_tensor_data(file.tensors);
  ASSERT_GE(bytes.size(), data.size());
  EXPECT_TRUE(std::equal(data.begin(), data.end(), bytes.end() - static_cast<long>(data.size())));
  EXPECT_EQ(file.metadata.at(key::kContentHash),
            "sha256:" + evade::sha256_hex(data.data(), data.size()));
}

// Pins the generator and the format: the same seed gives the same bits on every platform.
TEST(PolicyModel, RandomPoliciesAreReproducible) {
  const SafetensorsFile file = evade::policy_to_safetensors(small_model());
  EXPECT_EQ(file.metadata.at(key::kContentHash),
            "sha256:349789fafd1d5894c3d5b6a7ee4e9a3c5c74e3aa5a9f72d82684d7ff0f3b0a74");
  EXPECT_EQ(evade::serialize_safetensors(file),
            evade::serialize_safetensors(evade::policy_to_safetensors(small_model())));
  const PolicyModel other = evade::make_random_policy("paper", {8, 4}, 2, true);
  EXPECT_FALSE(same_bits(other.mu_w, small_model().mu_w));
  EXPECT_EQ(evade::sha256_hex(nullptr, 0),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(PolicyModel, RandomPoliciesUsePytorchLinearInitBounds) {
  const PolicyModel model = evade::make_random_policy("rich", {64, 32}, 3, true);
  EXPECT_EQ(model.obs_dim, evade::kRichObsDim);
  const auto check = [](const std::vector<float>& values, int inputs) {
    const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(inputs)));
    float largest = 0;
    for (const float value : values) largest = std::max(largest, std::fabs(value));
    EXPECT_LE(largest, bound);
    EXPECT_GT(largest, 0.8f * bound) << "values should spread over the range";
  };
  check(model.weights[0], evade::kRichObsDim);
  check(model.biases[0], evade::kRichObsDim);
  check(model.weights[1], 64);
  check(model.mu_w, 32);
  for (const float var : model.obs_var) EXPECT_GT(var, 0.0f);
  EXPECT_THROW(evade::make_random_policy("papr", {4}, 1, false), std::invalid_argument);
  EXPECT_THROW(evade::make_random_policy("paper", {}, 1, false), std::invalid_argument);
  EXPECT_THROW(evade::make_random_policy("paper", {4, 0}, 1, false), std::invalid_argument);
}

TEST(PolicyModel, SupportsAnyNumberOfHiddenLayers) {
  for (const std::vector<int>& hidden : {std::vector<int>{5}, std::vector<int>{7, 6, 5, 4}}) {
    const PolicyModel model = evade::make_random_policy("rich", hidden, 11, false);
    const SafetensorsFile file = evade::policy_to_safetensors(model);
    EXPECT_NE(file.find("latent_pi." + std::to_string(2 * (hidden.size() - 1)) + ".weight"),
              nullptr);
    EXPECT_EQ(file.find("obs_rms.mean"), nullptr);
    const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
    const PolicyModel loaded = evade::policy_from_safetensors(
        evade::parse_safetensors(bytes.data(), bytes.size(), "mem"), "mem");
    expect_same_model(loaded, model);
    EXPECT_EQ(loaded.mu_w.size(), static_cast<size_t>(6 * hidden.back()));
  }
}

TEST(PolicyModel, RefusesNonFiniteWeights) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  expect_refused([&](SafetensorsFile& f) { find_tensor(f, "latent_pi.2.weight")->values[9] = nan; },
                 {"tensor 'latent_pi.2.weight'", "element 9 (row 1, column 1)", "NaN"});
  expect_refused([&](SafetensorsFile& f) { find_tensor(f, "mu.bias")->values[5] = inf; },
                 {"tensor 'mu.bias'", "element 5", "+Inf"});
  expect_refused([&](SafetensorsFile& f) { find_tensor(f, "obs_rms.mean")->values[0] = -inf; },
                 {"tensor 'obs_rms.mean'", "-Inf"});
  expect_refused([&](SafetensorsFile& f) { find_tensor(f, "log_std.weight")->values[0] = nan; },
                 {"tensor 'log_std.weight'", "NaN"});
}

TEST(PolicyModel, NonFiniteWeightInAFileIsReportedWithItsByteOffset) {
  SafetensorsFile file = evade::policy_to_safetensors(small_model());
  find_tensor(file, "mu.weight")->values[3] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const SafetensorsFile parsed = evade::parse_safetensors(bytes.data(), bytes.size(), "p");
  const uint64_t tensor_offset = parsed.find("mu.weight")->file_offset;
  try {
    evade::policy_from_safetensors(parsed, "p");
    ADD_FAILURE() << "NaN accepted";
  } catch (const ModelFileError& error) {
    EXPECT_EQ(error.field(), "tensor 'mu.weight'");
    ASSERT_TRUE(error.has_byte_offset()) << error.what();
    EXPECT_EQ(error.byte_offset(), tensor_offset + 3 * 4);
    uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= uint32_t{bytes[error.byte_offset() + i]} << (8 * i);
    EXPECT_EQ(bits & 0x7f800000u, 0x7f800000u) << "the offset points at the NaN";
  }
}

TEST(PolicyModel, RefusesAWrongLayout) {
  expect_refused(
      [](SafetensorsFile& f) { f.metadata[key::kObsLayout] = "papr"; },
      {"metadata 'obs_layout'", "unknown observation layout 'papr'", "paper (20)", "rich (32)"});
  // Layout and weights disagree: rich needs 32 inputs.
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kObsLayout] = "rich"; },
                 {"tensor 'latent_pi.0.weight'", "takes 20 observations", "'rich' has 32"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kObsDim] = "32"; },
                 {"metadata 'obs_dim'", "is 32"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kObsDim] = "twenty"; },
                 {"metadata 'obs_dim'", "not an integer"});
}

TEST(PolicyModel, RefusesShapesThatDisagree) {
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* mu = find_tensor(f, "mu.weight");
        mu->shape = {5, 4};
        mu->values.resize(20);
      },
      {"tensor 'mu.weight'", "[5, 4]", "expected [6, 4]"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* w = find_tensor(f, "latent_pi.2.weight");
        w->shape = {4, 7};
        w->values.resize(28);
      },
      {"tensor 'latent_pi.2.weight'", "expected [4, 8]", "width of latent_pi.0.weight"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* b = find_tensor(f, "latent_pi.0.bias");
        b->shape = {2, 4};
      },
      {"tensor 'latent_pi.0.bias'", "expected [8]"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* v = find_tensor(f, "obs_rms.var");
        v->shape = {19};
        v->values.resize(19);
      },
      {"tensor 'obs_rms.var'", "expected [20]"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor* b = find_tensor(f, "mu.bias");
        b->shape = {6, 0};
        b->values.clear();
      },
      {"tensor 'mu.bias'", "[6, 0]", "expected [6]"});
  expect_refused([](SafetensorsFile& f) { find_tensor(f, "mu.bias")->values.push_back(0); },
                 {"tensor 'mu.bias'", "does not match its 7 values"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kActDim] = "7"; },
                 {"metadata 'act_dim'", "6 joint speeds"});
}

TEST(PolicyModel, RefusesMissingAndUnexpectedTensors) {
  const auto erase = [](const std::string& name) {
    return [name](SafetensorsFile& f) {
      for (auto it = f.tensors.begin(); it != f.tensors.end(); ++it)
        if (it->name == name) {
          f.tensors.erase(it);
          return;
        }
    };
  };
  expect_refused(erase("latent_pi.0.weight"), {"tensor 'latent_pi.0.weight'", "missing"});
  expect_refused(erase("latent_pi.2.bias"), {"tensor 'latent_pi.2.bias'", "missing"});
  expect_refused(erase("log_std.bias"), {"tensor 'log_std.bias'", "missing"});
  expect_refused(erase("obs_rms.var"), {"tensor 'obs_rms.var'", "missing", "both"});
  // latent_pi.2.weight gone: latent_pi.2.bias is left over.
  expect_refused(erase("latent_pi.2.weight"),
                 {"tensor 'latent_pi.2.bias'", "not part of the hidden layer chain"});
  expect_refused(
      [](SafetensorsFile& f) {
        Tensor extra;
        extra.name = "critic.qf0.0.weight";
        extra.shape = {1};
        extra.values = {0};
        f.tensors.push_back(extra);
      },
      {"tensor 'critic.qf0.0.weight'", "model.policy.actor.state_dict()"});
  expect_refused(
      [](SafetensorsFile& f) {
        for (Tensor& t : f.tensors) t.name = "actor." + t.name;
      },
      {"tensor 'latent_pi.0.weight'", "missing", "model.policy.actor.state_dict()"});
  expect_refused([](SafetensorsFile& f) { f.tensors.push_back(f.tensors[0]); }, {"appears twice"});
}

TEST(PolicyModel, RefusesUnknownVersionsAndSettings) {
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kFormatVersion] = "2"; },
                 {"metadata 'format_version'", "unknown format version 2", "reads version 1"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kFormatVersion] = "1.0"; },
                 {"metadata 'format_version'", "not an integer"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kFormat] = "keras"; },
                 {"metadata 'format'", "'keras'"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kActivation] = "tanh"; },
                 {"metadata 'activation'", "'tanh'"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kBenchmarkVersion] = "99"; },
                 {"metadata 'benchmark_version'", "version 99", "runs models of versions 1 to 2"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kBenchmarkVersion] = "0"; },
                 {"metadata 'benchmark_version'", "version 0"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kActionScale] = "1.5"; },
                 {"metadata 'action_scale'", "is 1.5"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kActionScale] = "nan"; },
                 {"metadata 'action_scale'", "not a finite number"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kObsNormEps] = "0"; },
                 {"metadata 'obs_norm_eps'", "> 0"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kObsClip] = "-1"; },
                 {"metadata 'obs_clip'", "> 0"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kTrainingConfig] = "{\"lr\": 3e-4"; },
                 {"metadata 'training_config'", "invalid JSON"});
  for (const char* required : {key::kObsLayout, key::kObsClip, key::kContentHash, key::kGitCommit})
    expect_refused([&](SafetensorsFile& f) { f.metadata.erase(required); },
                   {"metadata '" + std::string(required) + "'", "missing"});
}

// Benchmark version 2 changed only the episode rules: a model trained under version 1 (the
// shipped policy is one) loads and keeps its version, so reports can say what it was trained on.
TEST(PolicyModel, ReadsModelsOfEveryCompatibleBenchmarkVersion) {
  const PolicyModel model = small_model(true);
  for (int version = evade::spec::kOldestModelBenchmarkVersion;
       version <= evade::spec::kBenchmarkVersion; ++version) {
    SafetensorsFile file = evade::policy_to_safetensors(model);
    file.metadata[key::kBenchmarkVersion] = std::to_string(version);
    const PolicyModel loaded = evade::policy_from_safetensors(file, "v.safetensors");
    EXPECT_EQ(loaded.benchmark_version, version);
  }
  const PolicyModel shipped =
      evade::read_policy_model(std::string(EVADE_SOURCE_DIR) + "/models/policy.safetensors");
  EXPECT_EQ(shipped.benchmark_version, 1);
}

TEST(PolicyModel, RefusesNegativeVariance) {
  expect_refused([](SafetensorsFile& f) { find_tensor(f, "obs_rms.var")->values[3] = -0.5f; },
                 {"tensor 'obs_rms.var'", "element 3", ">= 0"});
}

TEST(PolicyModel, RefusesABadContentHash) {
  // One weight changed by one ulp after the hash was taken.
  expect_refused(
      [](SafetensorsFile& f) {
        float& value = find_tensor(f, "latent_pi.0.weight")->values[17];
        value = std::nextafter(value, 1.0f);
      },
      {"metadata 'content_hash'", "hashes to sha256:", "corrupted"});
  expect_refused([](SafetensorsFile& f) { f.metadata[key::kContentHash] = "md5:1234"; },
                 {"metadata 'content_hash'", "64 lowercase hex"});
  expect_refused(
      [](SafetensorsFile& f) {
        std::string& hash = f.metadata[key::kContentHash];
        for (char& c : hash)
          if (c >= 'a' && c <= 'f') c = static_cast<char>(c - 'a' + 'A');
      },
      {"metadata 'content_hash'"});
}

// What an SB3 user writes: save_file(model.policy.actor.state_dict(), path) with no metadata or
// with {"format": "pt"}, VecNormalize statistics as float64.
TEST(PolicyModel, ReadsAPlainSb3ActorWithDefaults) {
  const PolicyModel model = small_model(false);
  for (const bool pt_tag : {false, true}) {
    SafetensorsFile file = evade::policy_to_safetensors(model);
    file.metadata.clear();
    if (pt_tag) file.metadata["format"] = "pt";
    const PolicyModel loaded = evade::policy_from_safetensors(file, "sb3.safetensors");
    EXPECT_EQ(loaded.layout_name, "paper");
    EXPECT_EQ(loaded.obs_dim, 20);
    EXPECT_EQ(loaded.hidden, (std::vector<int>{8, 4}));
    EXPECT_EQ(loaded.action_scale, evade::spec::kActionScale);
    EXPECT_EQ(loaded.activation, "relu");
    EXPECT_EQ(loaded.format_version, 1);
    EXPECT_EQ(loaded.benchmark_version, evade::spec::kBenchmarkVersion);
    EXPECT_EQ(loaded.obs_norm_eps, 1e-8);
    EXPECT_EQ(loaded.obs_clip, 10.0);
    EXPECT_TRUE(loaded.content_hash.empty());
    EXPECT_TRUE(same_bits(loaded.mu_w, model.mu_w));
  }

  // The rich layout cannot be guessed from 32 inputs; naming it is enough.
  SafetensorsFile rich =
      evade::policy_to_safetensors(evade::make_random_policy("rich", {4}, 5, false));
  rich.metadata.clear();
  try {
    evade::policy_from_safetensors(rich, "sb3.safetensors");
    ADD_FAILURE() << "32 inputs without a layout name accepted";
  } catch (const ModelFileError& error) {
    EXPECT_NE(std::string(error.what()).find("metadata 'obs_layout'"), std::string::npos);
  }
  rich.metadata[key::kObsLayout] = "rich";
  EXPECT_EQ(evade::policy_from_safetensors(rich, "sb3.safetensors").layout_name, "rich");
}

TEST(PolicyModel, ReadsAHandWrittenSb3FileWithFloat64Statistics) {
  // obs_rms statistics as VecNormalize keeps them (float64), weights float32, no metadata.
  SafetensorsFile weights = evade::policy_to_safetensors(small_model(false));
  weights.metadata.clear();
  const std::vector<uint8_t> weight_bytes = evade::serialize_safetensors(weights);
  const SafetensorsFile parsed =
      evade::parse_safetensors(weight_bytes.data(), weight_bytes.size(), "w");
  // Rebuild the header by hand with two F64 tensors appended after the F32 data.
  std::string header = "{";
  uint64_t offset = 0;
  std::vector<uint8_t> data(
      weight_bytes.end() - static_cast<long>(evade::serialize_tensor_data(parsed.tensors).size()),
      weight_bytes.end());
  for (const Tensor& t : parsed.tensors) {
    const uint64_t end = offset + 4 * t.values.size();
    header += (header.size() > 1 ? "," : "") + std::string("\"") + t.name +
              "\":{\"dtype\":\"F32\",\"shape\":[";
    for (size_t i = 0; i < t.shape.size(); ++i)
      header += (i ? "," : "") + std::to_string(t.shape[i]);
    header += "],\"data_offsets\":[" + std::to_string(offset) + "," + std::to_string(end) + "]}";
    offset = end;
  }
  for (const char* name : {"obs_rms.mean", "obs_rms.var"}) {
    header += std::string(",\"") + name +
              "\":{\"dtype\":\"F64\",\"shape\":[20],\"data_offsets\":[" + std::to_string(offset) +
              "," + std::to_string(offset + 160) + "]}";
    offset += 160;
    for (int i = 0; i < 20; ++i) {
      const double value = 0.25 * (i + 1);
      uint64_t bits;
      std::memcpy(&bits, &value, 8);
      for (int b = 0; b < 8; ++b) data.push_back(static_cast<uint8_t>(bits >> (8 * b)));
    }
  }
  header += "}";
  header.append((8 - header.size() % 8) % 8, ' ');
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 8; ++i)
    bytes.push_back(static_cast<uint8_t>(uint64_t{header.size()} >> (8 * i)));
  bytes.insert(bytes.end(), header.begin(), header.end());
  bytes.insert(bytes.end(), data.begin(), data.end());

  const PolicyModel loaded = evade::policy_from_safetensors(
      evade::parse_safetensors(bytes.data(), bytes.size(), "sb3"), "sb3");
  EXPECT_TRUE(loaded.has_obs_norm);
  EXPECT_EQ(loaded.obs_var[19], 5.0f);
  EXPECT_EQ(loaded.obs_mean[0], 0.25f);
  EXPECT_TRUE(same_bits(loaded.mu_w, small_model().mu_w));
}

TEST(PolicyModel, WriterRefusesModelsItCouldNotReadBack) {
  PolicyModel model = small_model();
  model.weights[1][0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(evade::policy_to_safetensors(model), ModelFileError);
  model = small_model();
  model.weights[0].pop_back();
  try {
    evade::policy_to_safetensors(model);
    ADD_FAILURE() << "short weights accepted";
  } catch (const ModelFileError& error) {
    EXPECT_EQ(error.field(), "weights[0]");
  }
  model = small_model();
  model.layout_name = "rich";
  EXPECT_THROW(evade::policy_to_safetensors(model), ModelFileError);
  model = small_model();
  model.hidden.clear();
  EXPECT_THROW(evade::policy_to_safetensors(model), ModelFileError);
  model = small_model();
  model.format_version = 2;
  EXPECT_THROW(evade::policy_to_safetensors(model), ModelFileError);
}

// --- the evade-model command line ---

struct RunResult {
  int status;
  std::string output;  // stdout and stderr
};

RunResult run_tool(const std::string& arguments, const std::string& output_path) {
  const std::string command =
      std::string(EVADE_BIN_DIR) + "/evade-model " + arguments + " > " + output_path + " 2>&1";
  const int raw = std::system(command.c_str());
  std::ifstream in(output_path);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

TEST(EvadeModelTool, WritesAndDescribesRandomModels) {
  TempDir dir;
  const std::string model = dir.file("m.safetensors");
  const std::string log = dir.file("log.txt");
  RunResult result =
      run_tool("random --layout paper --hidden 8,4 --seed 1 --obs-norm --out " + model, log);
  ASSERT_EQ(result.status, 0) << result.output;
  result = run_tool("info " + model, log);
  EXPECT_EQ(result.status, 0) << result.output;
  for (const char* fragment :
       {"paper (20 observations)", "8,4 (relu)", "obs norm          on",
        "sha256:349789fafd1d5894c3d5b6a7ee4e9a3c5c74e3aa5a9f72d82684d7ff0f3b0a74 (verified)",
        "latent_pi.2.weight", "[4, 8]", "'obs_layout'"})
    EXPECT_NE(result.output.find(fragment), std::string::npos) << fragment << "\n" << result.output;

  result = run_tool("random --hidden 4 --bare --out " + model, log);
  ASSERT_EQ(result.status, 0) << result.output;
  result = run_tool("info " + model, log);
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("not verified"), std::string::npos) << result.output;

  result = run_tool("random --hidden 4,x --out " + model, log);
  EXPECT_NE(result.status, 0);
  EXPECT_NE(result.output.find("--hidden"), std::string::npos) << result.output;
  dir.remove_files();
}

TEST(EvadeModelTool, InfoExitsWithStatus2OnABadFile) {
  TempDir dir;
  const std::string model = dir.file("m.safetensors");
  const std::string log = dir.file("log.txt");
  ASSERT_EQ(run_tool("random --hidden 4 --out " + model, log).status, 0);
  std::ifstream in(model, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  {
    std::ofstream out(model, std::ios::binary | std::ios::trunc);
    out << bytes.substr(0, 100);
  }
  RunResult result = run_tool("info " + model, log);
  EXPECT_EQ(result.status, 2);
  EXPECT_NE(result.output.find("evade-model info: error: " + model + ": header length"),
            std::string::npos)
      << result.output;
  result = run_tool("info " + dir.path() + "/absent.safetensors", log);
  EXPECT_EQ(result.status, 2) << result.output;
  dir.remove_files();
}

}  // namespace
