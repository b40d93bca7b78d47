#include "python_controller.hpp"

#include "array_conversion.hpp"
#include "evade/runtime/benchmark_spec.hpp"

namespace evade::python {

PythonController::PythonController(pybind11::object fn, ObsLayout layout)
    : fn_(std::move(fn)), layout_(layout) {
  reset();
}

PythonController::~PythonController() {
  pybind11::gil_scoped_acquire gil;  // the callable's reference count is Python's
  fn_ = pybind11::object();
}

void PythonController::reset() {
  obs_state_reset(&state_);
}

void PythonController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  float obs[kMaxObsDim];
  FkResult<float> fk;
  build_observation(layout_, in, &state_, obs, &fk);
  float action[kActionDim];
  {
    pybind11::gil_scoped_acquire gil;
    const int dim = obs_layout_info(layout_).dim;
    const pybind11::object result = fn_(float_array(obs, {dim}));
    const auto a = as_float32(result, "controller result");
    require_vector(a, "controller result", kActionDim);
    require_finite(a.data(), kActionDim, "controller result");
    for (int j = 0; j < kActionDim; ++j) action[j] = a.data()[j];
  }
  obs_state_record_action(&state_, action);
  const float scale = static_cast<float>(spec::kActionScale);
  for (int j = 0; j < kActionDim; ++j) qdot_cmd[j] = static_cast<double>(action[j] * scale);
}

}  // namespace evade::python
