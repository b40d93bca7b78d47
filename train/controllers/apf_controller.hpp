// ApfController: the runtime APF (runtime/apf.hpp) as an evaluator Controller, `apf:PARAMS.json`.
//
// It runs exactly what the firmware runs: float parameters and arithmetic, and the obstacle
// velocity from the runtime's estimator (obs_update_velocity) over the observed centres.
#pragma once

#include "controllers/controller.hpp"
#include "evade/runtime/apf.hpp"
#include "evade/runtime/observation.hpp"

namespace evade {

class ApfController : public Controller {
 public:
  // Throws std::invalid_argument if a parameter is outside its admissible range.
  explicit ApfController(const ApfParams<double>& params);
  void reset() override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;

  // Terms of the last step (distances, active points, ...).
  const ApfTerms<float>& last_terms() const { return terms_; }
  const ApfParams<float>& params() const { return params_; }

 private:
  ApfParams<float> params_;
  ObsState state_;
  ApfTerms<float> terms_ = {};
};

}  // namespace evade
