#include "evade/model_file/random_policy.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "evade/runtime/splitmix64.hpp"

namespace evade {
namespace {

std::vector<float> uniform_values(SplitMix64& rng, size_t count, double lo, double hi) {
  std::vector<float> values(count);
  for (float& value : values) value = static_cast<float>(rng.uniform(lo, hi));  // rounded once
  return values;
}

}  // namespace

PolicyModel make_random_policy(const std::string& layout, std::vector<int> hidden, uint64_t seed,
                               bool with_obs_norm) {
  ObsLayoutInfo info{};
  if (!find_obs_layout(layout.c_str(), &info))
    throw std::invalid_argument("make_random_policy: unknown observation layout '" + layout + "'");
  if (hidden.empty())
    throw std::invalid_argument("make_random_policy: at least one hidden layer is needed");
  for (const int width : hidden)
    if (width < 1)
      throw std::invalid_argument("make_random_policy: hidden widths must be >= 1, got " +
                                  std::to_string(width));

  SplitMix64 rng(seed);
  PolicyModel model;
  model.layout_name = info.name;
  model.obs_dim = info.dim;
  model.act_dim = kActionDim;
  model.hidden = hidden;
  // Tensors are drawn in the order: layers (weights, then bias), mu, log_std, obs_rms.
  size_t inputs = static_cast<size_t>(info.dim);
  for (const int width : hidden) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(inputs));
    model.weights.push_back(
        uniform_values(rng, static_cast<size_t>(width) * inputs, -bound, bound));
    model.biases.push_back(uniform_values(rng, static_cast<size_t>(width), -bound, bound));
    inputs = static_cast<size_t>(width);
  }
  const double bound = 1.0 / std::sqrt(static_cast<double>(inputs));
  const size_t head = static_cast<size_t>(kActionDim);
  model.mu_w = uniform_values(rng, head * inputs, -bound, bound);
  model.mu_b = uniform_values(rng, head, -bound, bound);
  model.log_std_w = uniform_values(rng, head * inputs, -bound, bound);
  model.log_std_b = uniform_values(rng, head, -bound, bound);
  model.has_obs_norm = with_obs_norm;
  if (with_obs_norm) {
    model.obs_mean = uniform_values(rng, static_cast<size_t>(info.dim), -1.0, 1.0);
    model.obs_var = uniform_values(rng, static_cast<size_t>(info.dim), 0.05, 2.05);
  }
  model.training_config_json = nlohmann::json{
      {"generator", "make_random_policy"},
      {"hidden", hidden},
      {"obs_norm", with_obs_norm},
      {"seed", seed}}.dump();
  return model;
}

}  // namespace evade
