// PolicyController: a trained policy model file run by the reference evaluator
// (runtime policy_eval.hpp), the controller behind `evade eval --controller policy:FILE`.
// Per cycle: raw inputs -> the runtime observation builder (the model's layout, with its
// ObsState) -> policy -> record the action -> qdot = action * action_scale [rad/s]. The result is
// bit-identical to the code evade-codegen generates from the same file.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "evade/codegen/prepared_policy.hpp"

namespace evade {

class PolicyController : public Controller {
 public:
  // The prepared model is immutable and shared by all controllers of a factory.
  // latency_comp: a rich model's observation built as rich_stamped (same entries, from the
  // measurement stamps: velocity over capture times, centre extrapolated to now).
  // arithmetic: the dense layers' multiply-add (docs/arithmetic.md); kFma gives the bits of the
  // code `evade-codegen --arithmetic fma` generates from the same file.
  explicit PolicyController(std::shared_ptr<const PreparedPolicy> policy, bool latency_comp = false,
                            PolicyArithmetic arithmetic = PolicyArithmetic::kStrict);
  void reset() override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;

  // The float commands of the last step (what generated code returns), and its observation.
  const float* last_qdot() const { return qdot_; }
  const std::vector<float>& last_observation() const { return obs_; }

 private:
  std::shared_ptr<const PreparedPolicy> policy_;
  PolicyView view_;  // the policy's, its layout compensated and arithmetic set as asked
  ObsState state_{};
  FkResult<float> fk_{};
  std::vector<float> obs_;
  std::vector<float> scratch_;
  float qdot_[kActionDim] = {};
};

// Reads and prepares a model file for PolicyController; throws std::invalid_argument with the
// reader's message (file, field, problem, byte offset) if the file is unusable.
std::shared_ptr<const PreparedPolicy> load_policy_for_controller(const std::string& path);

}  // namespace evade
