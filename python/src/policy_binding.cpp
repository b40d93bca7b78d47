// Policy: a model file run by the reference evaluator (runtime/policy_eval.hpp), the network of
// `evade eval --controller policy:FILE` and bit-identical to the code evade-codegen generates.
// act() is policy_eval per row; controller() steps from raw inputs by policy_controller_step,
// as the generated controller_step does. arithmetic "fma" gives the bits of
// `evade-codegen --arithmetic fma` code (docs/arithmetic.md).
#include <pybind11/stl.h>

#include <memory>

#include "array_conversion.hpp"
#include "bindings.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "evade/model_file/policy_model.hpp"

namespace evade::python {

namespace {

PolicyArithmetic arithmetic_option(const std::string& name) {
  PolicyArithmetic a;
  if (!find_policy_arithmetic(name.c_str(), &a))
    throw std::invalid_argument("arithmetic: '" + name + "': must be strict or fma");
  return a;
}

class PyPolicy {
 public:
  PyPolicy(const std::string& path, const std::string& arithmetic)
      : path_(path),
        policy_(std::make_shared<const PreparedPolicy>(read_policy_model(path),
                                                       arithmetic_option(arithmetic))) {}

  const std::string& path() const { return path_; }
  int obs_dim() const { return policy_->view().obs_dim; }
  std::string obs_layout() const { return policy_->model().layout_name; }
  std::string arithmetic() const {
    return policy_->view().arithmetic == PolicyArithmetic::kFma ? "fma" : "strict";
  }

  // Action in [-1, 1] for one observation (obs_dim,) or a batch (N, obs_dim).
  py::array_t<float> act(py::handle obs) const {
    const auto o = as_float32(obs, "obs");
    bool batched = false;
    const py::ssize_t rows = require_rows(o, "obs", obs_dim(), &batched);
    py::array_t<float> out = batched ? py::array_t<float>({rows, py::ssize_t{kActionDim}})
                                     : py::array_t<float>({py::ssize_t{kActionDim}});
    std::vector<float> scratch(static_cast<size_t>(policy_->scratch_floats()));
    const float* in = o.data();
    float* action = out.mutable_data();
    for (py::ssize_t r = 0; r < rows; ++r)
      policy_eval(policy_->view(), in + r * obs_dim(), action + r * kActionDim, scratch.data());
    return out;
  }

  py::dict metadata() const {
    const PolicyModel& m = policy_->model();
    py::dict d;
    d["obs_layout"] = m.layout_name;
    d["obs_dim"] = m.obs_dim;
    d["act_dim"] = m.act_dim;
    d["hidden"] = m.hidden;
    d["activation"] = m.activation;
    d["action_scale"] = m.action_scale;
    d["has_obs_norm"] = m.has_obs_norm;
    d["obs_norm_eps"] = m.obs_norm_eps;
    d["obs_clip"] = m.obs_clip;
    d["format_version"] = m.format_version;
    d["benchmark_version"] = m.benchmark_version;
    d["training_config"] = m.training_config_json;
    d["git_commit"] = m.git_commit;
    d["content_hash"] = m.content_hash;
    return d;
  }

  std::shared_ptr<const PreparedPolicy> prepared() const { return policy_; }

 private:
  std::string path_;
  std::shared_ptr<const PreparedPolicy> policy_;
};

// One controller instance: raw inputs -> qdot_cmd [rad/s], with its own observation state.
class PyPolicyController {
 public:
  explicit PyPolicyController(std::shared_ptr<const PreparedPolicy> policy)
      : policy_(std::move(policy)),
        obs_(static_cast<size_t>(policy_->view().obs_dim)),
        scratch_(static_cast<size_t>(policy_->scratch_floats())) {
    reset();
  }

  void reset() { obs_state_reset(&state_); }

  py::array_t<float> step(py::handle q, py::handle target, py::handle obstacle_centre,
                          float obstacle_radius, float obstacle_age, uint32_t obstacle_new) {
    RawInputs in{};
    copy_vector(q, "q", ur5e::kNumJoints, in.q);
    copy_vector(target, "target", 3, in.target);
    copy_vector(obstacle_centre, "obstacle_centre", 3, in.obstacle_centre);
    in.obstacle_radius = obstacle_radius;
    in.obstacle_age = obstacle_age;
    in.obstacle_new = obstacle_new;
    float qdot[kActionDim];
    FkResult<float> fk;
    policy_controller_step(policy_->view(), in, &state_, obs_.data(), &fk, scratch_.data(), qdot);
    return float_array(qdot, {kActionDim});
  }

  py::array_t<float> observation() const {
    return float_array(obs_.data(), {static_cast<py::ssize_t>(obs_.size())});
  }

 private:
  static void copy_vector(py::handle obj, const char* name, int n, float* out) {
    const auto a = as_float32(obj, name);
    require_vector(a, name, n);
    for (int i = 0; i < n; ++i) out[i] = a.data()[i];
  }

  std::shared_ptr<const PreparedPolicy> policy_;
  ObsState state_{};
  std::vector<float> obs_;
  std::vector<float> scratch_;
};

}  // namespace

void bind_policy(py::module_& m) {
  py::class_<PyPolicyController>(m, "PolicyController")
      .def("reset", &PyPolicyController::reset)
      .def("step", &PyPolicyController::step, py::arg("q"), py::arg("target"),
           py::arg("obstacle_centre"), py::arg("obstacle_radius"), py::arg("obstacle_age") = 0.0f,
           py::arg("obstacle_new") = 1u)
      .def_property_readonly("observation", &PyPolicyController::observation);
  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&, const std::string&>(), py::arg("path"),
           py::arg("arithmetic") = "strict")
      .def("act", &PyPolicy::act, py::arg("obs"))
      .def("controller",
           [](const PyPolicy& p) { return std::make_unique<PyPolicyController>(p.prepared()); })
      .def_property_readonly("metadata", &PyPolicy::metadata)
      .def_property_readonly("path", &PyPolicy::path)
      .def_property_readonly("obs_dim", &PyPolicy::obs_dim)
      .def_property_readonly("obs_layout", &PyPolicy::obs_layout)
      .def_property_readonly("arithmetic", &PyPolicy::arithmetic);
}

}  // namespace evade::python
