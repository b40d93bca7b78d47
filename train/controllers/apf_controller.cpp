#include "controllers/apf_controller.hpp"

#include <stdexcept>
#include <string>

namespace evade {

ApfController::ApfController(const ApfParams<double>& params)
    : params_(apf_params_cast<float>(params)) {
  const int bad = apf_first_invalid_param(params_);
  if (bad >= 0)
    throw std::invalid_argument(std::string("ApfController: parameter ") + kApfParamInfo[bad].name +
                                " = " + std::to_string(apf_param(params, bad)) +
                                " is outside its admissible range");
  obs_state_reset(&state_);
}

void ApfController::reset() {
  obs_state_reset(&state_);
}

void ApfController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  float velocity[3];
  obs_update_velocity(&state_, in.obstacle_centre, velocity);
  float qdot[ur5e::kNumJoints];
  apf_joint_velocity(params_, in.q, in.target, in.obstacle_centre, in.obstacle_radius, velocity,
                     qdot, &terms_);
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = qdot[j];
}

}  // namespace evade
