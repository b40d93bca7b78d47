// PythonController: a Python callable as an evaluator Controller, so a Python agent runs the
// benchmark protocol of `evade eval`. Per cycle, as PolicyController: raw inputs -> the runtime
// observation builder (the given layout, with its ObsState) -> fn(obs) -> the action (6 values
// in policy units, float32) is remembered for the observation -> qdot = action * float(pi).
// The callable runs with the GIL taken, so evaluator threads take turns in Python.
#pragma once

#include <pybind11/pybind11.h>

#include "controllers/controller.hpp"

namespace evade::python {

class PythonController : public Controller {
 public:
  PythonController(pybind11::object fn, ObsLayout layout);
  ~PythonController() override;
  void reset() override;
  // Throws pybind11::error_already_set (the callable raised) or pybind11::value_error (its
  // result is not 6 finite float32/float64 values).
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;

 private:
  pybind11::object fn_;
  ObsLayout layout_;
  ObsState state_{};
};

}  // namespace evade::python
