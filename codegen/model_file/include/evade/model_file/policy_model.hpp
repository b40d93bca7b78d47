// The trained SAC actor as a model file, policy.safetensors, and its in-memory form PolicyModel.
//
// Tensors (float32) follow Stable-Baselines3's SAC actor state_dict, so a model an SB3 user saves
// with safetensors.torch.save_file(model.policy.actor.state_dict(), ...) is readable:
//   latent_pi.{2k}.weight [hidden[k], in_k]   latent_pi.{2k}.bias [hidden[k]]   k = 0, 1, ...
//       (nn.Sequential of Linear, ReLU, Linear, ReLU, ...: the Linear layers sit at even indices;
//        in_0 = obs_dim, in_k = hidden[k-1])
//   mu.weight      [6, hidden.back()]   mu.bias      [6]
//   log_std.weight [6, hidden.back()]   log_std.bias [6]
//   obs_rms.mean   [obs_dim]            obs_rms.var  [obs_dim]   (only with observation norm)
// The controller computes a = tanh(mu(latent_pi(norm(obs)))), qdot_cmd = a * action_scale, where
// norm(o) = clip((o - mean) / sqrt(var + obs_norm_eps), -obs_clip, obs_clip) as SB3 VecNormalize.
//
// Metadata (all values are strings, as safetensors requires):
//   format "evade-policy", format_version "1", obs_layout ("paper", "rich"), obs_dim, act_dim "6",
//   action_scale, activation "relu", benchmark_version, training_config (JSON text, may be
//   empty), git_commit (may be empty), content_hash (content_hash.hpp), obs_norm_eps, obs_clip.
//   Numbers are written in shortest round-trip form (std::to_chars).
//
// Reading a file with format "evade-policy" requires every key above; each is checked against
// the tensors and this build (known layout whose size matches latent_pi.0.weight, act_dim 6,
// relu, format version 1, a benchmark version from spec::kOldestModelBenchmarkVersion (1) to this
// build's (version 2 changed only the episode rules), this action scale, finite values, var >= 0,
// hash). A file without "format" (or with the Hugging Face tag "pt"), as an SB3 user would save it,
// is read with defaults for the keys it lacks: format_version 1, obs_layout "paper" if the
// observation size is 20 (any other size is refused: name the layout), action_scale
// spec::kActionScale, activation relu, benchmark_version spec::kBenchmarkVersion, obs_norm_eps
// 1e-8 and obs_clip 10 (VecNormalize defaults), no config, commit or hash. Keys it does have are
// checked as for an evade file. Unknown metadata keys are ignored; unknown tensors are refused.
//
// Quantized models (int8 weights, docs/arithmetic.md "int8 weights"): the weights the controller
// uses, latent_pi.{2k}.weight and mu.weight, may be stored as I8 with a scale tensor each:
//   NAME (e.g. latent_pi.0.weight) I8 [out, in], every element in [-127, 127] (symmetric: -128 is
//                                  refused)
//   NAME_scale                     F32 [out], one per output row, every element finite and > 0
// and the network's weight is W[j][i] = policy_dequantize(q[j][i], scale[j]) = float(q) * scale[j]
// rounded once (runtime quantized_weight.hpp); those products must be finite. Either all of these
// weights are I8 or none is; I8 is refused for every other tensor (biases, log_std.weight,
// obs_rms stay float), and so is a _scale tensor without an I8 weight, an I8 weight without its
// _scale, or a _scale of the wrong shape. Every refusal names the tensor and element, e.g.
// "tensor 'latent_pi.0.weight_scale'[3]". `evade-model quantize` writes such a file from a float
// one (quantize_policy.hpp). The content hash covers the data region as stored (1 byte per I8).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "evade/model_file/safetensors.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/observation_layout.hpp"

namespace evade {

constexpr const char* kPolicyFormat = "evade-policy";
constexpr int kPolicyFormatVersion = 1;
constexpr double kDefaultObsNormEps = 1e-8;  // SB3 VecNormalize(epsilon=1e-8)
constexpr double kDefaultObsClip = 10.0;     // SB3 VecNormalize(clip_obs=10.0)

// The metadata keys of a model file.
namespace policy_key {
constexpr const char* kFormat = "format";
constexpr const char* kFormatVersion = "format_version";
constexpr const char* kObsLayout = "obs_layout";
constexpr const char* kObsDim = "obs_dim";
constexpr const char* kActDim = "act_dim";
constexpr const char* kActionScale = "action_scale";
constexpr const char* kActivation = "activation";
constexpr const char* kBenchmarkVersion = "benchmark_version";
constexpr const char* kTrainingConfig = "training_config";
constexpr const char* kGitCommit = "git_commit";
constexpr const char* kContentHash = "content_hash";
constexpr const char* kObsNormEps = "obs_norm_eps";
constexpr const char* kObsClip = "obs_clip";
}  // namespace policy_key

// A quantized weight matrix as stored: q row-major [out][in] like the float matrix, one scale
// per row (output).
struct QuantizedMatrix {
  std::vector<int8_t> q;
  std::vector<float> scale;
};

struct PolicyModel {
  std::string layout_name = "paper";  // a name in kObsLayouts
  int obs_dim = kPaperObsDim;
  int act_dim = kActionDim;
  std::vector<int> hidden;  // hidden layer widths, at least one

  // Hidden layer k: weights[k] is row-major [hidden[k]][in_k], biases[k] has hidden[k] values.
  std::vector<std::vector<float>> weights;
  std::vector<std::vector<float>> biases;
  std::vector<float> mu_w, mu_b;            // [act_dim][hidden.back()], [act_dim]
  std::vector<float> log_std_w, log_std_b;  // same shapes; unused by the deterministic controller

  // A quantized model (int8 weights): quantized_hidden[k] and quantized_mu are what the file
  // stores, and weights[k] and mu_w hold the effective weights policy_dequantize(q, scale[row])
  // that everything else (reference evaluator, golden vectors, evade eval) uses. The writer refuses
  // a model whose float weights are not exactly those products.
  bool quantized = false;
  std::vector<QuantizedMatrix> quantized_hidden;  // [hidden.size()]
  QuantizedMatrix quantized_mu;

  bool has_obs_norm = false;
  std::vector<float> obs_mean, obs_var;  // [obs_dim] each, when has_obs_norm
  // Doubles, as VecNormalize computes in float64; the strings round-trip exactly.
  double obs_norm_eps = kDefaultObsNormEps;
  double obs_clip = kDefaultObsClip;

  double action_scale = spec::kActionScale;
  std::string activation = "relu";
  int format_version = kPolicyFormatVersion;
  int benchmark_version = spec::kBenchmarkVersion;
  std::string training_config_json;  // JSON text, or empty if unknown
  std::string git_commit;            // empty if unknown
  // "sha256:..." as read from the file (empty if it had none); policy_to_safetensors recomputes
  // it and ignores this field.
  std::string content_hash;
};

// Interprets and validates a parsed file; source names it in error messages (ModelFileError).
PolicyModel policy_from_safetensors(const SafetensorsFile& file, const std::string& source);

// The file for a model, with all metadata and the content hash. The result is validated with
// policy_from_safetensors, so a model that could not be read back is refused here already.
SafetensorsFile policy_to_safetensors(const PolicyModel& model);

// read_safetensors + policy_from_safetensors.
PolicyModel read_policy_model(const std::string& path);
// policy_to_safetensors + write_safetensors_atomic.
void write_policy_model_atomic(const std::string& path, const PolicyModel& model);

}  // namespace evade
