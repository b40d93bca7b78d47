// Evaluates the canonical arithmetic, so strict FP for the whole file (docs/arithmetic.md).
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "controllers/policy_controller.hpp"

#include <stdexcept>

#include "evade/model_file/policy_model.hpp"

namespace evade {

PolicyController::PolicyController(std::shared_ptr<const PreparedPolicy> policy, bool latency_comp,
                                   PolicyArithmetic arithmetic)
    : policy_(std::move(policy)),
      view_(policy_->view()),
      obs_(static_cast<size_t>(policy_->view().obs_dim), 0.0f),
      scratch_(static_cast<size_t>(policy_->scratch_floats()), 0.0f) {
  if (latency_comp) view_.layout = latency_compensated(view_.layout);
  view_.arithmetic = arithmetic;
  reset();
}

void PolicyController::reset() {
  obs_state_reset(&state_);
  for (float& q : qdot_) q = 0.0f;
}

void PolicyController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  policy_controller_step(view_, in, &state_, obs_.data(), &fk_, scratch_.data(), qdot_);
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = static_cast<double>(qdot_[j]);
}

std::shared_ptr<const PreparedPolicy> load_policy_for_controller(const std::string& path) {
  if (path.empty())
    throw std::invalid_argument("controller 'policy' needs a model file: policy:PATH");
  try {
    return std::make_shared<const PreparedPolicy>(read_policy_model(path));
  } catch (const std::exception& e) {
    throw std::invalid_argument("controller 'policy': cannot use model file: " +
                                std::string(e.what()));
  }
}

}  // namespace evade
