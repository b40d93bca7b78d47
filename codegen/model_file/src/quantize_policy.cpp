#include "evade/model_file/quantize_policy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "evade/runtime/quantized_weight.hpp"
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

namespace evade {
namespace {

// Quantizes the row-major [rows][cols] matrix w in place (w becomes the effective weights).
QuantizedMatrix quantize_matrix(const std::string& name, int rows, int cols,
                                std::vector<float>* w) {
  if (w->size() != static_cast<size_t>(rows) * static_cast<size_t>(cols))
    throw std::invalid_argument(name + ": " + std::to_string(w->size()) + " values for a " +
                                std::to_string(rows) + " x " + std::to_string(cols) + " matrix");
  QuantizedMatrix quantized;
  quantized.q.resize(w->size());
  quantized.scale.resize(static_cast<size_t>(rows));
  for (int j = 0; j < rows; ++j) {
    float* row = w->data() + static_cast<size_t>(j) * cols;
    float max_abs = 0.0f;
    for (int i = 0; i < cols; ++i) max_abs = std::fmax(max_abs, std::fabs(row[i]));
    float scale = 1.0f;  // a row of zeros: any scale > 0 gives q = 0
    if (max_abs > 0.0f) scale = max_abs / static_cast<float>(kPolicyInt8Max);
    if (!(scale > 0.0f))
      throw std::invalid_argument(name + " row " + std::to_string(j) + ": max |w| " +
                                  std::to_string(max_abs) +
                                  " is too small for an int8 scale (underflows to 0)");
    quantized.scale[j] = scale;
    for (int i = 0; i < cols; ++i) {
      double q = std::nearbyint(static_cast<double>(row[i]) / static_cast<double>(scale));
      q = std::fmin(std::fmax(q, -kPolicyInt8Max), kPolicyInt8Max);
      const auto stored = static_cast<int8_t>(q);
      quantized.q[static_cast<size_t>(j) * cols + i] = stored;
      row[i] = policy_dequantize(stored, scale);
      if (!std::isfinite(row[i]))  // max |w| within an ulp of FLT_MAX: 127 * scale rounds up
        throw std::invalid_argument(name + " row " + std::to_string(j) +
                                    ": the int8 weight times its scale overflows float");
    }
  }
  return quantized;
}

}  // namespace

PolicyModel quantize_policy(const PolicyModel& model) {
  if (model.quantized)
    throw std::invalid_argument("the model is already quantized (its weights are int8)");
  PolicyModel out = model;
  out.quantized = true;
  out.quantized_hidden.clear();
  int in = model.obs_dim;
  for (size_t k = 0; k < out.hidden.size(); ++k) {
    if (k >= out.weights.size()) throw std::invalid_argument("fewer weight matrices than layers");
    out.quantized_hidden.push_back(quantize_matrix("latent_pi." + std::to_string(2 * k) + ".weight",
                                                   out.hidden[k], in, &out.weights[k]));
    in = out.hidden[k];
  }
  out.quantized_mu = quantize_matrix("mu.weight", out.act_dim, in, &out.mu_w);
  out.content_hash.clear();  // a different model; the writer computes its hash
  return out;
}

}  // namespace evade
