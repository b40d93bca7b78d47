// Golden vectors for generated code: fixed inputs (the same for every model of a layout) and the
// outputs the reference evaluator gives for them, compared bit for bit by tests and by the
// cross-compiler matrix (scripts/bitexact_matrix.sh).
#pragma once

#include <vector>

#include "evade/codegen/prepared_policy.hpp"

namespace evade {

constexpr int kRawInputFloats = 13;  // q[6], target[3], obstacle_centre[3], obstacle_radius
static_assert(sizeof(RawInputs) == kRawInputFloats * sizeof(float), "RawInputs has padding");

struct GoldenSet {
  // policy(): network inputs and actions, one row of obs_dim / act_dim floats per case.
  std::vector<std::vector<float>> policy_obs;
  std::vector<std::vector<float>> policy_action;
  // controller_step(): a sequence from reset(), raw inputs and qdot commands per step.
  std::vector<RawInputs> step_inputs;
  std::vector<std::vector<float>> step_qdot;
};

// Cases: zeros; realistic observations (from the step sequence); uniform in [-1, 1) and [-4, 4);
// large values (+-1000: saturated tanh, clipped normalisation); -0 and tiny values; one NaN.
// The step sequence (kGoldenSteps) moves the arm and the obstacle smoothly, so the rich layout's
// velocity estimate and previous action are exercised; its last step has a NaN joint angle.
constexpr int kGoldenSteps = 40;
GoldenSet make_golden_set(const PreparedPolicy& policy);

// The raw inputs of the golden step sequence (the same for every model).
std::vector<RawInputs> golden_step_inputs();

}  // namespace evade
