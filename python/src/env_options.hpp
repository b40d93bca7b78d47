// The environment options every binding takes by keyword (ReachEnv, VecEnv, evaluate), parsed by
// the same C++ functions as the CLI: dataset names, observation layouts, perception profiles.
#pragma once

#include <string>

#include "evade/runtime/observation_layout.hpp"
#include "sim/reach_env.hpp"

namespace evade::python {

// "1d" | "2d" | "3d" | "combined"; std::invalid_argument otherwise (as `evade eval --dataset`).
Dataset dataset_option(const std::string& name);
// A name in kObsLayouts; std::invalid_argument listing them otherwise.
ObsLayout obs_layout_option(const std::string& name);

struct EnvKeywords {
  bool obstacle = true;
  bool observation_noise = true;
  bool action_noise = true;
  std::string perception = "ideal";  // parse_perception's syntax
};
// EnvOptions for the keywords; a bad perception spec throws parse_perception's message.
EnvOptions env_options(const EnvKeywords& k);

}  // namespace evade::python
