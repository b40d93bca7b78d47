// Seeded random policies for tests and placeholder models: the same seed gives the same bits on
// every platform (SplitMix64 and IEEE double arithmetic; no std:: distributions, whose output
// differs between standard libraries).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "evade/model_file/policy_model.hpp"

namespace evade {

// A policy for the named layout with the given hidden widths. Weights and biases of a layer with
// `in` inputs are uniform in [-1/sqrt(in), 1/sqrt(in)), as PyTorch's nn.Linear initialises them.
// With with_obs_norm, obs_rms.mean is uniform in [-1, 1) and obs_rms.var in [0.05, 2.05).
// Throws std::invalid_argument for an unknown layout or an empty / non-positive hidden list.
PolicyModel make_random_policy(const std::string& layout, std::vector<int> hidden, uint64_t seed,
                               bool with_obs_norm);

}  // namespace evade
