// Golden vectors for generated code: fixed inputs (the same for every model of a layout) and the
// outputs the reference evaluator gives for them, compared bit for bit by tests and by the
// cross-compiler matrix (scripts/bitexact_matrix.sh).
#pragma once

#include <vector>

#include "evade/codegen/prepared_policy.hpp"
#include "evade/runtime/safety_filter.hpp"

namespace evade {

// RawInputs as 32-bit words: q[6], target[3], obstacle_centre[3], obstacle_radius, obstacle_age
// (floats), obstacle_new (uint32). The name is the generated golden header's contract.
constexpr int kRawInputFloats = 15;
static_assert(sizeof(RawInputs) == kRawInputFloats * sizeof(float), "RawInputs has padding");

struct GoldenSet {
  // policy(): network inputs and actions, one row of obs_dim / act_dim floats per case.
  std::vector<std::vector<float>> policy_obs;
  std::vector<std::vector<float>> policy_action;
  // controller_step(): a sequence from reset(), raw inputs and qdot commands per step.
  std::vector<RawInputs> step_inputs;
  std::vector<std::vector<float>> step_qdot;
  // With a safety filter (controller_step = policy, then safety_filter_step): step_qdot is the
  // filtered command, step_filter_flags the filter's flags; and a second sequence from reset(),
  // an obstacle flying at the arm, on which the filter acts (its QP runs).
  bool has_filter = false;
  std::vector<uint32_t> step_filter_flags;
  std::vector<RawInputs> approach_inputs;
  std::vector<std::vector<float>> approach_qdot;
  std::vector<uint32_t> approach_filter_flags;
  // With a planning filter (planner 1) also a third sequence from reset(), an obstacle sweeping
  // to and fro through the flange (the forecast's fold; empty otherwise).
  std::vector<RawInputs> sweep_inputs;
  std::vector<std::vector<float>> sweep_qdot;
  std::vector<uint32_t> sweep_filter_flags;
};

// Cases: zeros; realistic observations (from the step sequence); uniform in [-1, 1) and [-4, 4);
// large values (+-1000: saturated tanh, clipped normalisation); -0 and tiny values; one NaN.
// The step sequence (kGoldenSteps) moves the arm and the obstacle smoothly, so the rich layout's
// velocity estimate and previous action are exercised; its last step has a NaN joint angle.
constexpr int kGoldenSteps = 40;
// With filter != nullptr the step outputs are those of the policy followed by the filter, and the
// approach sequence (kGoldenApproachSteps) is added.
GoldenSet make_golden_set(const PreparedPolicy& policy, const SafetyFilterConfig* filter = nullptr);

// The approach sequence: the arm at the start pose follows the filtered commands (q += qdot dt, as
// the robot would), an obstacle starts ~0.5 m from the flange and flies at it at 1.5 m/s; one
// cycle with a NaN obstacle centre at step 56: the policy's commands are NaN from then on (its
// previous action is NaN until reset()), so the filter ramps the arm to a stop to the end.
constexpr int kGoldenApproachSteps = 72;

// The sweep sequence (planning filter only): the arm as in the approach sequence; the target
// 0.1 m beyond the flange, an obstacle sweeping to and fro at 1.2 m/s along a segment centred on
// the target through the flange (half-length 0.2 m), so the forecast folds its line.
constexpr int kGoldenSweepSteps = 60;

// The raw inputs of the golden step sequence (the same for every model).
std::vector<RawInputs> golden_step_inputs();

}  // namespace evade
