// The matrix products of one SacAgent::update (train_actor, no demonstrations), with their
// shapes, expression forms and order: the baseline of BM_SacUpdateRoofline (Eigen, fp32) and of
// BM_SacUpdateRooflineDnnl (oneDNN, fp32 and bf16). Derived from the agent's options, so it
// follows the network sizes.
#pragma once

#include <vector>

#include "sac/sac_agent.hpp"

namespace evade::sac {

// One product of SacAgent::update, in Mlp's expression form: C = A B (forward), C = D X^T
// (weight gradient), C = W^T D (input gradient). Shapes: C is [m x n], the inner size is k.
struct Gemm {
  enum Form { kAB, kABt, kAtB } form;
  int m, n, k;
};

// Mlp::forward on sizes s (s[0] inputs) for a batch of b: one [s[l+1] x s[l]] x [s[l] x b] per
// layer.
inline void add_forward(const std::vector<int>& s, int b, std::vector<Gemm>* g) {
  for (size_t l = 0; l + 1 < s.size(); ++l) g->push_back({Gemm::kAB, s[l + 1], b, s[l]});
}

// Mlp::backward: per layer from the last, the weight gradient (when weight_grads) and the input
// gradient (for every layer but the first, and the first too when dX is wanted).
inline void add_backward(const std::vector<int>& s, int b, bool weight_grads, bool dx,
                         std::vector<Gemm>* g) {
  for (size_t l = s.size() - 1; l-- > 0;) {
    if (weight_grads) g->push_back({Gemm::kABt, s[l + 1], s[l], b});
    if (l > 0 || dx) g->push_back({Gemm::kAtB, s[l], b, s[l + 1]});
  }
}

// Every product of one SacAgent::update (train_actor, no demonstrations), in its order.
inline std::vector<Gemm> sac_update_gemms(const SacOptions& o, int b) {
  std::vector<int> latent = {o.obs_dim}, critic = {o.obs_dim + o.act_dim};
  latent.insert(latent.end(), o.hidden.begin(), o.hidden.end());
  critic.insert(critic.end(), o.hidden.begin(), o.hidden.end());
  critic.push_back(1);
  const std::vector<int> head = {o.hidden.back(), 2 * o.act_dim};
  std::vector<Gemm> g;
  for (int pass = 0; pass < 2; ++pass) {  // actor on next_obs, then on obs
    add_forward(latent, b, &g);
    add_forward(head, b, &g);
  }
  for (int i = 0; i < 2; ++i) add_forward(critic, b, &g);  // target critics
  for (int i = 0; i < 2; ++i) {                            // critic step
    add_forward(critic, b, &g);
    add_backward(critic, b, true, false, &g);
  }
  for (int i = 0; i < 2; ++i) add_forward(critic, b, &g);  // actor step through the critics
  for (int i = 0; i < 2; ++i) add_backward(critic, b, false, true, &g);
  add_backward(head, b, true, true, &g);
  add_backward(latent, b, true, false, &g);
  return g;
}

}  // namespace evade::sac
