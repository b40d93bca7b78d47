// PreparedPolicy: a model's arrays rearranged once for the reference evaluator (input-major
// weights, precomputed 1 / sqrt(var + eps)), owning its storage, with the PolicyView over it.
// The generator, the golden vectors and `evade eval --controller policy:FILE` all go through it,
// so they agree on what the model's network is.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "evade/model_file/policy_model.hpp"
#include "evade/runtime/policy_eval.hpp"

namespace evade {

class PreparedPolicy {
 public:
  // The model must be valid (as read_policy_model returns it); throws std::invalid_argument if
  // its sizes do not chain up or its layout is unknown. arithmetic: how eval() rounds the dense
  // layers' multiply-adds (docs/arithmetic.md), as the generated code of that arithmetic does.
  explicit PreparedPolicy(const PolicyModel& model,
                          PolicyArithmetic arithmetic = PolicyArithmetic::kStrict);
  // The view points into this object: neither copyable nor movable.
  PreparedPolicy(const PreparedPolicy&) = delete;
  PreparedPolicy& operator=(const PreparedPolicy&) = delete;

  const PolicyView& view() const { return view_; }
  const PolicyModel& model() const { return model_; }
  int scratch_floats() const { return policy_scratch_floats(view_); }

  // Input-major weights of hidden layer k ([in][out]) and of the mu head.
  const std::vector<float>& hidden_weights_t(int k) const { return weights_t_[k]; }
  const std::vector<float>& mu_weights_t() const { return mu_weights_t_; }
  const std::vector<float>& obs_inv_std() const { return obs_inv_std_; }

  // policy_eval with internal scratch (not thread-safe: call policy_eval with your own scratch
  // when sharing one PreparedPolicy between threads).
  void eval(const float* obs, float* action) const;

 private:
  PolicyModel model_;
  std::vector<std::vector<float>> weights_t_;
  std::vector<float> mu_weights_t_;
  std::vector<float> obs_inv_std_;
  std::vector<PolicyDenseView> hidden_views_;
  PolicyView view_{};
  mutable std::vector<float> scratch_;
};

// W [rows][cols] row-major -> W^T [cols][rows] row-major (floats, or the int8 of a quantized
// model); throws std::invalid_argument if w does not hold rows * cols values.
template <typename T>
std::vector<T> transpose(const std::vector<T>& w, int rows, int cols) {
  if (w.size() != static_cast<size_t>(rows) * static_cast<size_t>(cols))
    throw std::invalid_argument("transpose: " + std::to_string(w.size()) + " values for a " +
                                std::to_string(rows) + " x " + std::to_string(cols) + " matrix");
  std::vector<T> t(w.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      t[static_cast<size_t>(c) * rows + r] = w[static_cast<size_t>(r) * cols + c];
  return t;
}

}  // namespace evade
