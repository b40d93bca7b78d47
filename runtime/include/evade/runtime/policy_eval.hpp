// The reference policy evaluator: a model's network over a non-owning view of its arrays, in the
// canonical arithmetic (docs/arithmetic.md). `evade eval --controller policy:FILE` runs it, and the
// code generator computes its golden vectors with it; generated code gives the same bits.
// Heap-free: the caller owns the weights, the scratch buffer and the observation state.
//
//   z      = normalise(obs)  (if the model has obs_rms; policy_normalise, per element)
//   h_0    = relu(W_0 z + b_0), h_k = relu(W_k h_{k-1} + b_k)
//   mu     = W_mu h_last + b_mu
//   (every multiply-add of a dense layer in the view's arithmetic: strict or fma)
//   action = det_tanh(mu)  in [-1, 1];  qdot_cmd = action * action_scale  [rad/s]
// If any network input z is NaN or +-Inf (a NaN observation, or an infinite one without
// normalisation), every action is NaN: ReLU would otherwise turn it into a plausible command.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>
#include <limits>

#include "evade/runtime/det_tanh.hpp"
#include "evade/runtime/observation.hpp"
#include "evade/runtime/policy_kernels.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

// One dense layer: out x in weights stored input-major, weights_t[i * out + j] = W[j][i].
struct PolicyDenseView {
  int in;
  int out;
  const float* weights_t;
  const float* bias;
};

struct PolicyView {
  ObsLayout layout;
  int obs_dim;
  int act_dim;
  int num_hidden;                 // >= 1
  const PolicyDenseView* hidden;  // [num_hidden], ReLU after each
  PolicyDenseView mu;             // hidden.back().out -> act_dim, no activation
  const float* obs_mean;          // [obs_dim], or nullptr without normalisation
  const float* obs_inv_std;       // [obs_dim] (policy_obs_inv_std), used with obs_mean
  float obs_clip;                 // float(obs_clip of the model)
  float action_scale;             // float(action_scale of the model)
  // The dense layers' multiply-add (docs/arithmetic.md): the model's network is the same, the
  // generated code of an `evade-codegen --arithmetic fma` policy gives these bits with kFma.
  PolicyArithmetic arithmetic = PolicyArithmetic::kStrict;
};

// 1 / sqrt(var + eps) computed once per element, in double (correctly rounded everywhere), then
// rounded to float: the multiplier policy_normalise uses.
inline float policy_obs_inv_std(float var, double eps) noexcept {
  return static_cast<float>(1.0 / std::sqrt(static_cast<double>(var) + eps));
}

inline int policy_max_width(const PolicyView& v) noexcept {
  int width = v.act_dim;
  for (int k = 0; k < v.num_hidden; ++k) width = v.hidden[k].out > width ? v.hidden[k].out : width;
  return width;
}

// Floats of scratch policy_eval needs: the network input and two layer buffers.
inline int policy_scratch_floats(const PolicyView& v) noexcept {
  return v.obs_dim + 2 * policy_max_width(v);
}

// True if the sizes chain up (obs_dim -> hidden... -> act_dim), the observation size is the
// layout's and every pointer the view needs is set.
inline bool policy_view_consistent(const PolicyView& v) noexcept {
  if (v.obs_dim != obs_layout_info(v.layout).dim || v.act_dim != kActionDim) return false;
  if (v.num_hidden < 1 || v.hidden == nullptr) return false;
  int in = v.obs_dim;
  for (int k = 0; k < v.num_hidden; ++k) {
    const PolicyDenseView& l = v.hidden[k];
    if (l.in != in || l.out < 1 || l.weights_t == nullptr || l.bias == nullptr) return false;
    in = l.out;
  }
  if (v.mu.in != in || v.mu.out != v.act_dim || v.mu.weights_t == nullptr || v.mu.bias == nullptr)
    return false;
  if (v.arithmetic != PolicyArithmetic::kStrict && v.arithmetic != PolicyArithmetic::kFma)
    return false;
  return v.obs_mean == nullptr || v.obs_inv_std != nullptr;
}

// action[act_dim] = policy(obs[obs_dim]); scratch holds policy_scratch_floats(v) floats.
inline void policy_eval(const PolicyView& v, const float* obs, float* action,
                        float* scratch) noexcept {
  float* z = scratch;
  float* a = scratch + v.obs_dim;
  float* b = a + policy_max_width(v);
  for (int i = 0; i < v.obs_dim; ++i)
    z[i] =
        v.obs_mean ? policy_normalise(obs[i], v.obs_mean[i], v.obs_inv_std[i], v.obs_clip) : obs[i];
  if (policy_any_non_finite(z, v.obs_dim)) {
    for (int j = 0; j < v.act_dim; ++j) action[j] = std::numeric_limits<float>::quiet_NaN();
    return;
  }
  const float* x = z;
  for (int k = 0; k < v.num_hidden; ++k) {
    const PolicyDenseView& l = v.hidden[k];
    policy_dense_input_major(l.in, l.out, l.weights_t, l.bias, x, a, true, v.arithmetic);
    x = a;
    float* t = a;
    a = b;
    b = t;
  }
  policy_dense_input_major(v.mu.in, v.mu.out, v.mu.weights_t, v.mu.bias, x, a, false, v.arithmetic);
  for (int j = 0; j < v.act_dim; ++j) action[j] = det_tanh(a[j]);
}

// One controller cycle: raw inputs -> observation (layout of the model, updating state) ->
// policy -> remember the action -> qdot_cmd[act_dim] in rad/s. obs receives the observation
// (obs_dim floats), fk the kinematics; scratch as for policy_eval.
inline void policy_controller_step(const PolicyView& v, const RawInputs& in, ObsState* state,
                                   float* obs, FkResult<float>* fk, float* scratch,
                                   float* qdot_cmd) noexcept {
  build_observation(v.layout, in, state, obs, fk);
  float action[kActionDim] = {};  // policy_eval writes act_dim of them (GCC cannot see it)
  policy_eval(v, obs, action, scratch);
  obs_state_record_action(state, action);
  for (int j = 0; j < v.act_dim; ++j) qdot_cmd[j] = action[j] * v.action_scale;
}

}  // namespace evade
EVADE_STRICT_FP_END
