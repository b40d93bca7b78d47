#include "env_options.hpp"

#include <stdexcept>

#include "sim/perception.hpp"

namespace evade::python {

Dataset dataset_option(const std::string& name) {
  Dataset d;
  if (!parse_dataset(name, &d))
    throw std::invalid_argument("dataset: unknown dataset '" + name +
                                "' (known: 1d, 2d, 3d, combined)");
  return d;
}

ObsLayout obs_layout_option(const std::string& name) {
  ObsLayoutInfo info;
  if (find_obs_layout(name.c_str(), &info)) return info.layout;
  std::string known;
  for (const ObsLayoutInfo& l : kObsLayouts)
    known += (known.empty() ? "" : ", ") + std::string(l.name);
  throw std::invalid_argument("obs_layout: unknown layout '" + name + "' (known: " + known + ")");
}

EnvOptions env_options(const EnvKeywords& k) {
  EnvOptions o;
  o.obstacle = k.obstacle;
  o.observation_noise = k.observation_noise;
  o.action_noise = k.action_noise;
  o.perception = parse_perception(k.perception);
  return o;
}

}  // namespace evade::python
