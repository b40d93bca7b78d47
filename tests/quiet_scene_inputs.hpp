// RawInputs of a quiet scene for controller tests: the arm near the benchmark's start pose, a
// target in front of it, a 5 cm obstacle up and away, a fresh measurement (age 0, new), as ideal
// perception delivers every cycle. Tests change what they need.
#pragma once

#include "evade/runtime/observation.hpp"

namespace evade_test {

inline evade::RawInputs quiet_scene_inputs() {
  evade::RawInputs in{};
  const float q[6] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};
  for (int j = 0; j < 6; ++j) in.q[j] = q[j];
  in.target[0] = 0.5f;
  in.target[2] = 0.4f;
  in.obstacle_centre[0] = 0.9f;
  in.obstacle_centre[2] = 1.0f;
  in.obstacle_radius = 0.05f;
  in.obstacle_new = 1;
  return in;
}

}  // namespace evade_test
