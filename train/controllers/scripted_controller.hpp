// ScriptedController: the "no avoidance" baseline. A straight-line Cartesian servo of the flange
// to the target through the damped least-squares inverse of the flange Jacobian; it ignores the
// obstacle entirely.
#pragma once

#include "controllers/controller.hpp"

namespace evade {

struct ScriptedControllerOptions {
  double gain = 4.0;       // [1/s] Cartesian P gain on the target error
  double max_speed = 1.0;  // [m/s] flange speed cap
  double damping = 0.05;   // [m] damped least-squares lambda
};

class ScriptedController : public Controller {
 public:
  explicit ScriptedController(ScriptedControllerOptions options = {}) : options_(options) {}
  void reset() override {}
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;

 private:
  ScriptedControllerOptions options_;
};

// ZeroController: commands zero velocity (holds the start pose).
class ZeroController : public Controller {
 public:
  void reset() override {}
  void step(const RawInputs&, double qdot_cmd[ur5e::kNumJoints]) override {
    for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = 0.0;
  }
};

}  // namespace evade
