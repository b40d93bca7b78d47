// Rearranges the model's values; eval() runs the reference evaluator, so this file is strict FP.
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "evade/codegen/prepared_policy.hpp"

#include <stdexcept>
#include <string>

namespace evade {

PreparedPolicy::PreparedPolicy(const PolicyModel& model, PolicyArithmetic arithmetic)
    : model_(model) {
  ObsLayoutInfo layout{};
  if (!find_obs_layout(model_.layout_name.c_str(), &layout))
    throw std::invalid_argument("PreparedPolicy: unknown observation layout '" +
                                model_.layout_name + "'");
  const size_t layers = model_.hidden.size();
  if (layers == 0 || model_.weights.size() != layers || model_.biases.size() != layers)
    throw std::invalid_argument("PreparedPolicy: hidden layer lists disagree");
  int in = model_.obs_dim;
  for (size_t k = 0; k < layers; ++k) {
    const int out = model_.hidden[k];
    if (model_.biases[k].size() != static_cast<size_t>(out))
      throw std::invalid_argument("PreparedPolicy: bias " + std::to_string(k) + " has " +
                                  std::to_string(model_.biases[k].size()) + " values, expected " +
                                  std::to_string(out));
    weights_t_.push_back(transpose(model_.weights[k], out, in));
    in = out;
  }
  mu_weights_t_ = transpose(model_.mu_w, model_.act_dim, in);
  if (model_.mu_b.size() != static_cast<size_t>(model_.act_dim))
    throw std::invalid_argument("PreparedPolicy: mu.bias size disagrees with act_dim");
  for (size_t k = 0; k < layers; ++k) {
    const int layer_in = k == 0 ? model_.obs_dim : model_.hidden[k - 1];
    hidden_views_.push_back(
        {layer_in, model_.hidden[k], weights_t_[k].data(), model_.biases[k].data()});
  }
  view_.layout = layout.layout;
  view_.obs_dim = model_.obs_dim;
  view_.act_dim = model_.act_dim;
  view_.num_hidden = static_cast<int>(layers);
  view_.hidden = hidden_views_.data();
  view_.mu = {in, model_.act_dim, mu_weights_t_.data(), model_.mu_b.data()};
  if (model_.has_obs_norm) {
    if (model_.obs_mean.size() != static_cast<size_t>(model_.obs_dim) ||
        model_.obs_var.size() != static_cast<size_t>(model_.obs_dim))
      throw std::invalid_argument("PreparedPolicy: obs_rms sizes disagree with obs_dim");
    for (const float var : model_.obs_var)
      obs_inv_std_.push_back(policy_obs_inv_std(var, model_.obs_norm_eps));
    view_.obs_mean = model_.obs_mean.data();
    view_.obs_inv_std = obs_inv_std_.data();
  }
  view_.obs_clip = static_cast<float>(model_.obs_clip);
  view_.action_scale = static_cast<float>(model_.action_scale);
  view_.arithmetic = arithmetic;
  if (!policy_view_consistent(view_))
    throw std::invalid_argument("PreparedPolicy: the model's sizes do not match layout '" +
                                model_.layout_name + "' and " + std::to_string(kActionDim) +
                                " actions");
  scratch_.assign(static_cast<size_t>(policy_scratch_floats(view_)), 0.0f);
}

void PreparedPolicy::eval(const float* obs, float* action) const {
  policy_eval(view_, obs, action, scratch_.data());
}

}  // namespace evade
