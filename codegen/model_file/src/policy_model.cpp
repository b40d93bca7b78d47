#include "evade/model_file/policy_model.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <system_error>

#include "bounded_json.hpp"
#include "evade/model_file/content_hash.hpp"
#include "evade/runtime/float_bits.hpp"
#include "evade/runtime/quantized_weight.hpp"

namespace evade {
namespace {

constexpr int kMaxTrainingConfigDepth = 64;
constexpr double kActionScaleTolerance = 1e-12;  // relative; the string round-trips exactly

std::string tensor_field(const std::string& name) {
  return "tensor " + quote_for_message(name);
}
std::string metadata_field(const std::string& key) {
  return "metadata " + quote_for_message(key);
}

std::string latent_weight_name(size_t layer) {
  return "latent_pi." + std::to_string(2 * layer) + ".weight";
}
std::string latent_bias_name(size_t layer) {
  return "latent_pi." + std::to_string(2 * layer) + ".bias";
}

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

// Whole-string integer, as written by std::to_chars: no sign but '-', no spaces.
bool parse_int(const std::string& text, int* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, *value);
  return error == std::errc() && ptr == end && !text.empty();
}

bool parse_finite_double(const std::string& text, double* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, *value);
  return error == std::errc() && ptr == end && !text.empty() && std::isfinite(*value);
}

std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// A float for messages: "NaN", "+Inf", "-Inf" or the shortest round-trip decimal.
std::string float_text(float value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);  // shortest float
  return std::string(buffer, result.ptr);
}

std::string scale_name(const std::string& weight_name) {
  return weight_name + "_scale";
}

std::string known_layouts_text() {
  std::string text;
  for (const ObsLayoutInfo& info : kObsLayouts)
    text +=
        (text.empty() ? "" : ", ") + std::string(info.name) + " (" + std::to_string(info.dim) + ")";
  return text;
}

// Interprets a SafetensorsFile as a policy; every refusal names the tensor or metadata key.
class PolicyReader {
 public:
  PolicyReader(const SafetensorsFile& file, const std::string& source)
      : file_(file), source_(source) {}

  PolicyModel read() {
    index_tensors();
    read_format();
    PolicyModel model;
    model.format_version = read_int_key(policy_key::kFormatVersion, kPolicyFormatVersion);
    if (model.format_version != kPolicyFormatVersion)
      fail(metadata_field(policy_key::kFormatVersion),
           "unknown format version " + std::to_string(model.format_version) +
               "; this build reads version " + std::to_string(kPolicyFormatVersion) +
               " (written by a newer evade?)");
    read_layers(&model);
    check_no_unexpected_tensors();
    read_layout(&model);
    read_scalars(&model);
    check_values(model);
    check_content_hash(&model);
    return model;
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         uint64_t offset = ModelFileError::kNoOffset) const {
    throw ModelFileError(source_, field, problem, offset);
  }

  void index_tensors() {
    for (const Tensor& tensor : file_.tensors) {
      if (!tensors_.emplace(tensor.name, &tensor).second)
        fail(tensor_field(tensor.name), "appears twice");
      check_shape_matches_values(tensor);
    }
  }

  // Files from parse_safetensors are consistent; one assembled in memory might not be.
  void check_shape_matches_values(const Tensor& tensor) const {
    if (!shape_holds(tensor.shape, tensor.values.size()))
      fail(tensor_field(tensor.name), "shape " + shape_text(tensor.shape) + " does not match its " +
                                          std::to_string(tensor.values.size()) + " values");
  }

  const std::string* metadata(const char* key) const {
    const auto it = file_.metadata.find(key);
    return it == file_.metadata.end() ? nullptr : &it->second;
  }

  // The value of key; nullptr if absent from a foreign file, an error if absent from an evade one.
  const std::string* lookup(const char* key) const {
    const std::string* value = metadata(key);
    if (value == nullptr && is_evade_file_)
      fail(metadata_field(key), std::string("missing; every \"") + kPolicyFormat +
                                    "\" file has it (the writer was incomplete or the key was "
                                    "renamed)");
    return value;
  }

  int read_int_key(const char* key, int fallback) const {
    const std::string* text = lookup(key);
    if (text == nullptr) return fallback;
    int value = 0;
    if (!parse_int(*text, &value))
      fail(metadata_field(key), quote_for_message(*text) + " is not an integer");
    return value;
  }

  double read_double_key(const char* key, double fallback) const {
    const std::string* text = lookup(key);
    if (text == nullptr) return fallback;
    double value = 0;
    if (!parse_finite_double(*text, &value))
      fail(metadata_field(key), quote_for_message(*text) + " is not a finite number");
    return value;
  }

  std::string read_string_key(const char* key, const std::string& fallback) const {
    const std::string* text = lookup(key);
    return text == nullptr ? fallback : *text;
  }

  void read_format() {
    const std::string* format = metadata(policy_key::kFormat);
    if (format == nullptr || *format == "pt") return;  // saved by an SB3 / Hugging Face user
    if (*format != kPolicyFormat)
      fail(metadata_field(policy_key::kFormat),
           quote_for_message(*format) + " is not a policy model format (expected \"" +
               kPolicyFormat + "\", or no format / \"pt\" for a plain SB3 actor state_dict)");
    is_evade_file_ = true;
  }

  const Tensor* find(const std::string& name) {
    const auto it = tensors_.find(name);
    if (it == tensors_.end()) return nullptr;
    used_.insert(name);
    return it->second;
  }

  const Tensor& require(const std::string& name, const std::string& hint) {
    const Tensor* tensor = find(name);
    if (tensor == nullptr) fail(tensor_field(name), "missing" + hint);
    return *tensor;
  }

  // A tensor of the given shape, with "what" saying what its dimensions are.
  void expect_shape(const Tensor& tensor, const std::vector<int64_t>& shape,
                    const std::string& what) const {
    if (tensor.shape != shape)
      fail(tensor_field(tensor.name), "has shape " + shape_text(tensor.shape) + ", expected " +
                                          shape_text(shape) + " (" + what + ")");
  }

  // A [rows, cols] matrix with positive sizes that fit an int.
  void expect_matrix(const Tensor& tensor) const {
    if (tensor.shape.size() != 2 || tensor.shape[0] < 1 || tensor.shape[1] < 1 ||
        tensor.shape[0] > INT_MAX || tensor.shape[1] > INT_MAX)
      fail(tensor_field(tensor.name),
           "has shape " + shape_text(tensor.shape) + ", expected a [out, in] weight matrix");
  }

  void read_layers(PolicyModel* model) {
    std::string hint =
        " (an SB3 SAC actor state_dict has latent_pi.0.weight, latent_pi.0.bias, ..., mu.weight, "
        "mu.bias, log_std.weight, log_std.bias)";
    if (tensors_.count("actor.latent_pi.0.weight"))
      hint += "; this looks like model.policy.state_dict(): save model.policy.actor.state_dict()";
    int64_t inputs = 0;
    for (size_t layer = 0;; ++layer) {
      const std::string weight_name = latent_weight_name(layer);
      const Tensor* weight = layer == 0 ? &require(weight_name, hint) : find(weight_name);
      if (weight == nullptr) break;
      expect_matrix(*weight);
      if (layer == 0) inputs = weight->shape[1];
      const int64_t outputs = weight->shape[0];
      expect_shape(*weight, {outputs, inputs},
                   layer == 0 ? "hidden width, observation size"
                              : "hidden width, width of " + latent_weight_name(layer - 1));
      const Tensor& bias = require(latent_bias_name(layer), "");
      expect_shape(bias, {outputs}, "one per output of " + weight_name);
      model->hidden.push_back(static_cast<int>(outputs));
      QuantizedMatrix quantized;
      model->weights.push_back(read_weight(*weight, &quantized));
      model->quantized_hidden.push_back(std::move(quantized));
      model->biases.push_back(bias.values);
      inputs = outputs;
    }
    model->obs_dim = static_cast<int>(tensors_.at(latent_weight_name(0))->shape[1]);
    // A latent_pi tensor outside the chain means a gap or an odd index (ReLU has no weights).
    for (const auto& [name, tensor] : tensors_)
      if (name.rfind("latent_pi.", 0) == 0 && !used_.count(name))
        fail(tensor_field(name),
             "is not part of the hidden layer chain: layers are latent_pi.0, latent_pi.2, ... "
             "(nn.Linear at even indices, ReLU between) with no gaps, each with weight and bias");

    const int64_t last = model->hidden.back();
    const std::string head_shape =
        "6 joint speeds, width of " + latent_weight_name(model->hidden.size() - 1);
    const Tensor& mu_w = require("mu.weight", hint);
    expect_shape(mu_w, {kActionDim, last}, head_shape);
    const Tensor& mu_b = require("mu.bias", hint);
    expect_shape(mu_b, {kActionDim}, "6 joint speeds");
    const Tensor& log_std_w = require("log_std.weight", hint);
    expect_shape(log_std_w, {kActionDim, last}, head_shape);
    const Tensor& log_std_b = require("log_std.bias", hint);
    expect_shape(log_std_b, {kActionDim}, "6 joint speeds");
    model->act_dim = kActionDim;
    model->mu_w = read_weight(mu_w, &model->quantized_mu);
    check_quantized_all_or_none(model);
    model->mu_b = mu_b.values;
    model->log_std_w = log_std_w.values;
    model->log_std_b = log_std_b.values;

    const Tensor* mean = find("obs_rms.mean");
    const Tensor* var = find("obs_rms.var");
    if ((mean == nullptr) != (var == nullptr))
      fail(tensor_field(mean ? "obs_rms.var" : "obs_rms.mean"),
           "missing; observation normalisation needs both obs_rms.mean and obs_rms.var");
    model->has_obs_norm = mean != nullptr;
    if (model->has_obs_norm) {
      expect_shape(*mean, {model->obs_dim}, "observation size");
      expect_shape(*var, {model->obs_dim}, "observation size");
      model->obs_mean = mean->values;
      model->obs_var = var->values;
    }
  }

  // The effective values of a [out, in] weight tensor. Stored quantized (I8 with NAME_scale, see
  // policy_model.hpp) they are policy_dequantize(q, scale[row]) and *quantized gets q and scale.
  std::vector<float> read_weight(const Tensor& weight, QuantizedMatrix* quantized) {
    const std::string scale_tensor = scale_name(weight.name);
    const Tensor* scale = find(scale_tensor);
    const bool int8 = weight.stored_dtype == "I8";
    weight_is_int8_.emplace_back(weight.name, int8);
    if (!int8) {
      if (scale != nullptr)
        fail(tensor_field(scale_tensor), "is the scale of quantized weights, but " +
                                             quote_for_message(weight.name) + " is " +
                                             weight.stored_dtype + ", not I8");
      return weight.values;
    }
    int8_weights_.insert(weight.name);
    if (scale == nullptr)
      fail(tensor_field(scale_tensor), "missing; the I8 weights " + quote_for_message(weight.name) +
                                           " need one F32 scale per output row");
    const int64_t rows = weight.shape[0];
    const auto cols = static_cast<uint64_t>(weight.shape[1]);
    expect_shape(*scale, {rows}, "one scale per output row of " + weight.name);
    if (scale->stored_dtype == "I8")
      fail(tensor_field(scale_tensor), "is I8; scales are float (F32)");
    for (size_t j = 0; j < scale->values.size(); ++j) {
      const float value = scale->values[j];
      if (std::isfinite(value) && value > 0) continue;
      fail(element_field(scale_tensor, j),
           "is " + float_text(value) + "; a quantization scale must be finite and > 0",
           element_offset(*scale, j));
    }
    quantized->q.resize(weight.values.size());
    quantized->scale = scale->values;
    std::vector<float> values(weight.values.size());
    for (size_t k = 0; k < weight.values.size(); ++k) {
      const float stored = weight.values[k];
      const uint64_t row = k / cols;
      const std::string where =
          element_field(weight.name, row) + "[" + std::to_string(k % cols) + "]";
      // Values parsed from I8 are integers in [-128, 127]; one built in memory may be anything.
      if (!(stored >= -kPolicyInt8Max && stored <= kPolicyInt8Max &&
            stored == static_cast<float>(static_cast<int>(stored))))
        fail(where,
             "is " + float_text(stored) +
                 "; quantized weights are integers in [-127, 127] "
                 "(symmetric: -128 has no positive counterpart)",
             element_offset(weight, k));
      quantized->q[k] = static_cast<int8_t>(stored);
      values[k] = policy_dequantize(quantized->q[k], quantized->scale[row]);
      if (!std::isfinite(values[k]))
        fail(element_field(scale_tensor, row),
             "is " + float_text(quantized->scale[row]) + ": times the weight " +
                 std::to_string(static_cast<int>(stored)) + " at " + where +
                 " it overflows float; every effective weight must be finite");
    }
    return values;
  }

  // Either every latent_pi / mu weight is I8 or none is (the generated code quantizes all).
  void check_quantized_all_or_none(PolicyModel* model) const {
    const auto& [first_name, first_int8] = weight_is_int8_.front();
    for (const auto& [name, int8] : weight_is_int8_)
      if (int8 != first_int8)
        fail(tensor_field(name), std::string("is ") + (int8 ? "I8" : "float") + ", but " +
                                     quote_for_message(first_name) + " is " +
                                     (first_int8 ? "I8" : "float") +
                                     "; a quantized model stores every latent_pi.*.weight and "
                                     "mu.weight as I8 with a _scale tensor, a float one none");
    model->quantized = first_int8;
    if (!first_int8) {
      model->quantized_hidden.clear();
      model->quantized_mu = QuantizedMatrix{};
    }
  }

  // "tensor 'NAME'[index]"
  static std::string element_field(const std::string& name, uint64_t index) {
    return tensor_field(name) + "[" + std::to_string(index) + "]";
  }

  static uint64_t element_offset(const Tensor& tensor, uint64_t index) {
    if (tensor.file_offset == 0) return ModelFileError::kNoOffset;
    return tensor.file_offset + index * safetensors_dtype_size(tensor.stored_dtype);
  }

  // I8 holds only the quantized weights; every other tensor is a float dtype.
  void check_int8_only_for_weights() const {
    for (const Tensor& tensor : file_.tensors)
      if (tensor.stored_dtype == "I8" && !int8_weights_.count(tensor.name))
        fail(tensor_field(tensor.name),
             "is I8; only latent_pi.*.weight and mu.weight may be stored quantized (I8 with a "
             "_scale tensor); biases, log_std, obs_rms and scales are float");
  }

  void check_no_unexpected_tensors() const {
    for (const auto& [name, tensor] : tensors_) {
      if (used_.count(name)) continue;
      std::string problem =
          "is not part of an SB3 SAC actor (latent_pi.0, latent_pi.2, ... Linear layers, mu, "
          "log_std, optional obs_rms.mean/var)";
      if (name.rfind("actor.", 0) == 0 || name.rfind("critic", 0) == 0)
        problem += "; save model.policy.actor.state_dict(), not model.policy.state_dict()";
      fail(tensor_field(name), problem);
    }
  }

  void read_layout(PolicyModel* model) const {
    const std::string* name = lookup(policy_key::kObsLayout);
    ObsLayoutInfo layout{};
    if (name == nullptr) {
      // An SB3 user's file without metadata: only the paper's observation is assumed.
      if (model->obs_dim != kPaperObsDim)
        fail(
            metadata_field(policy_key::kObsLayout),
            "missing, and latent_pi.0.weight takes " + std::to_string(model->obs_dim) +
                " observations, not the paper layout's " + std::to_string(kPaperObsDim) +
                "; add __metadata__ {\"obs_layout\": <name>} with one of: " + known_layouts_text());
      find_obs_layout("paper", &layout);
    } else if (!find_obs_layout(name->c_str(), &layout)) {
      fail(metadata_field(policy_key::kObsLayout), "unknown observation layout " +
                                                       quote_for_message(*name) +
                                                       " (known: " + known_layouts_text() + ")");
    }
    if (model->obs_dim != layout.dim)
      fail(tensor_field(latent_weight_name(0)),
           "takes " + std::to_string(model->obs_dim) + " observations, but obs_layout '" +
               layout.name + "' has " + std::to_string(layout.dim));
    const int obs_dim = read_int_key(policy_key::kObsDim, layout.dim);
    if (obs_dim != layout.dim)
      fail(metadata_field(policy_key::kObsDim), "is " + std::to_string(obs_dim) +
                                                    ", but obs_layout '" + layout.name + "' has " +
                                                    std::to_string(layout.dim));
    model->layout_name = layout.name;
  }

  void read_scalars(PolicyModel* model) const {
    const int act_dim = read_int_key(policy_key::kActDim, kActionDim);
    if (act_dim != kActionDim)
      fail(metadata_field(policy_key::kActDim), "is " + std::to_string(act_dim) +
                                                    "; the UR5e action has " +
                                                    std::to_string(kActionDim) + " joint speeds");

    model->action_scale = read_double_key(policy_key::kActionScale, spec::kActionScale);
    if (std::fabs(model->action_scale - spec::kActionScale) >
        kActionScaleTolerance * spec::kActionScale)
      fail(metadata_field(policy_key::kActionScale),
           "is " + format_double(model->action_scale) + ", but benchmark version " +
               std::to_string(spec::kBenchmarkVersion) + " commands qdot = a * " +
               format_double(spec::kActionScale));

    const std::string activation = read_string_key(policy_key::kActivation, "relu");
    if (activation != "relu" && activation != "ReLU")
      fail(metadata_field(policy_key::kActivation),
           quote_for_message(activation) + " is not supported (only relu, SB3's SAC default)");
    model->activation = "relu";

    model->benchmark_version = read_int_key(policy_key::kBenchmarkVersion, spec::kBenchmarkVersion);
    // Older benchmark versions share the action, reward and observation layouts (version 2
    // changed only the episode rules), so their models run unchanged.
    if (model->benchmark_version < spec::kOldestModelBenchmarkVersion ||
        model->benchmark_version > spec::kBenchmarkVersion)
      fail(metadata_field(policy_key::kBenchmarkVersion),
           "the model was trained for benchmark version " +
               std::to_string(model->benchmark_version) + ", this build implements version " +
               std::to_string(spec::kBenchmarkVersion) + " and runs models of versions " +
               std::to_string(spec::kOldestModelBenchmarkVersion) + " to " +
               std::to_string(spec::kBenchmarkVersion));

    model->obs_norm_eps = read_double_key(policy_key::kObsNormEps, kDefaultObsNormEps);
    if (!(model->obs_norm_eps > 0))
      fail(metadata_field(policy_key::kObsNormEps), "must be > 0 (it keeps sqrt(var + eps) > 0)");
    model->obs_clip = read_double_key(policy_key::kObsClip, kDefaultObsClip);
    if (!(model->obs_clip > 0)) fail(metadata_field(policy_key::kObsClip), "must be > 0");

    model->training_config_json = read_string_key(policy_key::kTrainingConfig, "");
    if (!model->training_config_json.empty()) {
      const char* text = model->training_config_json.data();
      parse_bounded_json(text, text + model->training_config_json.size(), kMaxTrainingConfigDepth,
                         kMaxHeaderJsonValues, source_,
                         metadata_field(policy_key::kTrainingConfig) + " (JSON text)", 0);
    }
    model->git_commit = read_string_key(policy_key::kGitCommit, "");
  }

  void check_finite(const Tensor& tensor) const {
    for (size_t i = 0; i < tensor.values.size(); ++i) {
      const float value = tensor.values[i];
      if (std::isfinite(value)) continue;
      std::string where = "element " + std::to_string(i);
      if (tensor.shape.size() == 2)
        where += " (row " + std::to_string(i / static_cast<uint64_t>(tensor.shape[1])) +
                 ", column " + std::to_string(i % static_cast<uint64_t>(tensor.shape[1])) + ")";
      const std::string what = std::isnan(value) ? "NaN" : (value > 0 ? "+Inf" : "-Inf");
      uint64_t offset = ModelFileError::kNoOffset;
      if (tensor.file_offset != 0)
        offset = tensor.file_offset + i * safetensors_dtype_size(tensor.stored_dtype);
      fail(tensor_field(tensor.name), where + " is " + what + "; every weight must be finite",
           offset);
    }
  }

  void check_values(const PolicyModel& model) const {
    check_int8_only_for_weights();
    for (const Tensor& tensor : file_.tensors) check_finite(tensor);
    if (!model.has_obs_norm) return;
    for (size_t i = 0; i < model.obs_var.size(); ++i)
      if (model.obs_var[i] < 0)
        fail(tensor_field("obs_rms.var"), "element " + std::to_string(i) + " is " +
                                              format_double(model.obs_var[i]) +
                                              "; a variance must be >= 0");
  }

  void check_content_hash(PolicyModel* model) const {
    const std::string* stated = lookup(policy_key::kContentHash);
    if (stated == nullptr) return;
    const std::string field = metadata_field(policy_key::kContentHash);
    const std::string prefix = kContentHashPrefix;
    const bool well_formed =
        stated->size() == prefix.size() + 64 && stated->compare(0, prefix.size(), prefix) == 0 &&
        stated->find_first_not_of("0123456789abcdef", prefix.size()) == std::string::npos;
    if (!well_formed)
      fail(field, quote_for_message(*stated) + " is not \"sha256:\" and 64 lowercase hex digits");
    const std::string actual = tensor_content_hash(file_.tensors);
    if (*stated != actual)
      fail(field, "the file says " + *stated + " but its tensor data hashes to " + actual +
                      " (corrupted or edited weights)");
    model->content_hash = actual;
  }

  const SafetensorsFile& file_;
  const std::string& source_;
  bool is_evade_file_ = false;
  std::map<std::string, const Tensor*> tensors_;
  std::set<std::string> used_;
  std::vector<std::pair<std::string, bool>> weight_is_int8_;  // each weight read, I8 or not
  std::set<std::string> int8_weights_;
};

// Builds a tensor from model fields, refusing a value count that disagrees with the shape.
Tensor make_tensor(const std::string& name, std::vector<int64_t> shape,
                   const std::vector<float>& values, const std::string& field_name) {
  int64_t count = 1;
  for (const int64_t dim : shape) {
    if (dim < 1)
      throw ModelFileError("policy_to_safetensors", field_name,
                           "sizes must be >= 1, shape would be " + shape_text(shape));
    count *= dim;  // each dim is an int, the product of two fits int64
  }
  if (static_cast<uint64_t>(count) != values.size())
    throw ModelFileError("policy_to_safetensors", field_name,
                         "has " + std::to_string(values.size()) + " values, but " + name +
                             " of shape " + shape_text(shape) + " needs " + std::to_string(count));
  Tensor tensor;
  tensor.name = name;
  tensor.shape = std::move(shape);
  tensor.values = values;
  return tensor;
}

// The stored tensors of a quantized weight matrix [rows, cols]: NAME as I8 and NAME_scale. The
// model's float weights must be exactly their products (the reader recomputes them from these).
void append_quantized(const std::string& name, int64_t rows, int64_t cols,
                      const QuantizedMatrix& quantized, const std::vector<float>& weights,
                      const std::string& field_name, std::vector<Tensor>* tensors) {
  const std::string source = "policy_to_safetensors";
  if (quantized.q.size() != static_cast<size_t>(rows * cols) ||
      weights.size() != quantized.q.size() || quantized.scale.size() != static_cast<size_t>(rows))
    throw ModelFileError(source, field_name,
                         "the quantized form has " + std::to_string(quantized.q.size()) +
                             " weights and " + std::to_string(quantized.scale.size()) +
                             " scales for a " + shape_text({rows, cols}) + " matrix");
  std::vector<float> stored(quantized.q.size());
  for (size_t k = 0; k < stored.size(); ++k) {
    stored[k] = quantized.q[k];
    const float effective =
        policy_dequantize(quantized.q[k], quantized.scale[k / static_cast<uint64_t>(cols)]);
    if (float_bits(effective) != float_bits(weights[k]))
      throw ModelFileError(source, field_name,
                           "element " + std::to_string(k) + " is " + float_text(weights[k]) +
                               ", not q * scale = " + float_text(effective) +
                               " (float weights edited without re-quantizing?)");
  }
  Tensor tensor = make_tensor(name, {rows, cols}, stored, field_name);
  tensor.stored_dtype = "I8";
  tensors->push_back(std::move(tensor));
  tensors->push_back(make_tensor(scale_name(name), {rows}, quantized.scale, field_name + " scale"));
}

// A weight matrix as stored: float, or quantized (NAME I8 + NAME_scale).
void append_weight(const PolicyModel& model, const std::string& name, int64_t rows, int64_t cols,
                   const std::vector<float>& weights, const QuantizedMatrix* quantized,
                   const std::string& field_name, std::vector<Tensor>* tensors) {
  if (model.quantized)
    append_quantized(name, rows, cols, *quantized, weights, field_name, tensors);
  else
    tensors->push_back(make_tensor(name, {rows, cols}, weights, field_name));
}

}  // namespace

PolicyModel policy_from_safetensors(const SafetensorsFile& file, const std::string& source) {
  return PolicyReader(file, source).read();
}

SafetensorsFile policy_to_safetensors(const PolicyModel& model) {
  const std::string source = "policy_to_safetensors";
  if (model.hidden.empty())
    throw ModelFileError(source, "hidden", "a policy needs at least one hidden layer");
  if (model.weights.size() != model.hidden.size() || model.biases.size() != model.hidden.size())
    throw ModelFileError(source, "weights", "need one weight matrix and bias per hidden layer");
  if (model.quantized && model.quantized_hidden.size() != model.hidden.size())
    throw ModelFileError(source, "quantized_hidden", "need one per hidden layer");
  SafetensorsFile file;
  int64_t inputs = model.obs_dim;
  for (size_t k = 0; k < model.hidden.size(); ++k) {
    const std::string layer = "[" + std::to_string(k) + "]";
    append_weight(model, latent_weight_name(k), model.hidden[k], inputs, model.weights[k],
                  model.quantized ? &model.quantized_hidden[k] : nullptr, "weights" + layer,
                  &file.tensors);
    file.tensors.push_back(
        make_tensor(latent_bias_name(k), {model.hidden[k]}, model.biases[k], "biases" + layer));
    inputs = model.hidden[k];
  }
  append_weight(model, "mu.weight", model.act_dim, inputs, model.mu_w, &model.quantized_mu, "mu_w",
                &file.tensors);
  file.tensors.push_back(make_tensor("mu.bias", {model.act_dim}, model.mu_b, "mu_b"));
  file.tensors.push_back(
      make_tensor("log_std.weight", {model.act_dim, inputs}, model.log_std_w, "log_std_w"));
  file.tensors.push_back(
      make_tensor("log_std.bias", {model.act_dim}, model.log_std_b, "log_std_b"));
  if (model.has_obs_norm) {
    file.tensors.push_back(
        make_tensor("obs_rms.mean", {model.obs_dim}, model.obs_mean, "obs_mean"));
    file.tensors.push_back(make_tensor("obs_rms.var", {model.obs_dim}, model.obs_var, "obs_var"));
  }

  auto& meta = file.metadata;
  meta[policy_key::kFormat] = kPolicyFormat;
  meta[policy_key::kFormatVersion] = std::to_string(model.format_version);
  meta[policy_key::kObsLayout] = model.layout_name;
  meta[policy_key::kObsDim] = std::to_string(model.obs_dim);
  meta[policy_key::kActDim] = std::to_string(model.act_dim);
  meta[policy_key::kActionScale] = format_double(model.action_scale);
  meta[policy_key::kActivation] = model.activation;
  meta[policy_key::kBenchmarkVersion] = std::to_string(model.benchmark_version);
  meta[policy_key::kTrainingConfig] = model.training_config_json;
  meta[policy_key::kGitCommit] = model.git_commit;
  meta[policy_key::kObsNormEps] = format_double(model.obs_norm_eps);
  meta[policy_key::kObsClip] = format_double(model.obs_clip);
  meta[policy_key::kContentHash] = tensor_content_hash(file.tensors);

  policy_from_safetensors(file, source);  // never write what cannot be read back
  return file;
}

PolicyModel read_policy_model(const std::string& path) {
  return policy_from_safetensors(read_safetensors(path), path);
}

void write_policy_model_atomic(const std::string& path, const PolicyModel& model) {
  write_safetensors_atomic(path, policy_to_safetensors(model));
}

}  // namespace evade
