// libFuzzer target: no input may crash, hang or read out of bounds in the model file reader, and
// whatever it accepts must survive a write/read round trip bit for bit (a quantized model's int8
// weights and scales included). An accepted float model must quantize (quantize_policy) to a file
// the reader accepts, with every effective weight float(q) * scale. Refusals are ModelFileError
// (std::invalid_argument from quantize_policy); any other exception escapes and is reported as a
// crash.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <stdexcept>

#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/quantize_policy.hpp"
#include "evade/model_file/safetensors.hpp"
#include "evade/runtime/quantized_weight.hpp"

namespace {

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

// serialize(parse(x)) must parse to the same metadata, names, shapes and value bits.
void check_round_trip(const evade::SafetensorsFile& file) {
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const evade::SafetensorsFile again =
      evade::parse_safetensors(bytes.data(), bytes.size(), "again");
  if (again.metadata != file.metadata || again.tensors.size() != file.tensors.size()) std::abort();
  for (size_t i = 0; i < file.tensors.size(); ++i) {
    const evade::Tensor& a = file.tensors[i];
    const evade::Tensor& b = again.tensors[i];
    if (a.name != b.name || a.shape != b.shape || !same_bits(a.values, b.values)) std::abort();
  }
}

bool same_quantized(const evade::QuantizedMatrix& a, const evade::QuantizedMatrix& b) {
  return a.q == b.q && same_bits(a.scale, b.scale);
}

// The model's float weights are exactly float(q) * scale of its stored form.
bool weights_are_products(const evade::QuantizedMatrix& q, const std::vector<float>& w) {
  if (q.q.size() != w.size() || q.scale.empty() || w.size() % q.scale.size() != 0) return false;
  const size_t cols = w.size() / q.scale.size();
  for (size_t k = 0; k < w.size(); ++k) {
    const float product = evade::policy_dequantize(q.q[k], q.scale[k / cols]);
    if (std::memcmp(&product, &w[k], sizeof product) != 0) return false;
  }
  return true;
}

void check_quantized(const evade::PolicyModel& model) {
  if (model.quantized_hidden.size() != model.weights.size()) std::abort();
  for (size_t k = 0; k < model.weights.size(); ++k)
    if (!weights_are_products(model.quantized_hidden[k], model.weights[k])) std::abort();
  if (!weights_are_products(model.quantized_mu, model.mu_w)) std::abort();
}

// An accepted model, written and read back, is the same model.
void check_model_round_trip(const evade::PolicyModel& model) {
  const evade::SafetensorsFile written = evade::policy_to_safetensors(model);
  const evade::PolicyModel again = evade::policy_from_safetensors(written, "again");
  if (!same_bits(again.mu_w, model.mu_w) || again.hidden != model.hidden) std::abort();
  if (again.quantized != model.quantized) std::abort();
  if (!model.quantized) return;
  check_quantized(again);
  for (size_t k = 0; k < model.quantized_hidden.size(); ++k)
    if (!same_quantized(again.quantized_hidden[k], model.quantized_hidden[k])) std::abort();
  if (!same_quantized(again.quantized_mu, model.quantized_mu)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  evade::SafetensorsFile file;
  try {
    file = evade::parse_safetensors(data, size, "fuzz");
  } catch (const evade::ModelFileError&) {
    return 0;
  }
  check_round_trip(file);
  try {
    const evade::PolicyModel model = evade::policy_from_safetensors(file, "fuzz");
    // An accepted policy must be writable and read back unchanged.
    check_model_round_trip(model);
    if (model.quantized) {
      check_quantized(model);
    } else {
      evade::PolicyModel quantized;
      try {
        quantized = evade::quantize_policy(model);
      } catch (const std::invalid_argument&) {  // a row too small for a positive scale
        return 0;
      }
      check_model_round_trip(quantized);
    }
  } catch (const evade::ModelFileError&) {
  }
  return 0;
}
