// ReachEnv: one train/sim ReachEnv with the gymnasium API. The action path is VecEnv's (clip to
// [-1, 1] in float, remember it for the observation, step_action), so a ReachEnv and row i of a
// VecEnv step alike; episode k of seed s is sample_episode(episode_rng(s, k)), as in `evade eval`.
// observation_space / action_space are added by python/evade/reach_env.py.
#include <algorithm>
#include <memory>
#include <stdexcept>

#include "array_conversion.hpp"
#include "bindings.hpp"
#include "env_options.hpp"
#include "eval/eval_json.hpp"
#include "json_value.hpp"

namespace evade::python {

namespace {

class PyReachEnv {
 public:
  PyReachEnv(const std::string& dataset, const std::string& obs_layout, const EnvKeywords& k,
             uint64_t seed)
      : dataset_(dataset_option(dataset)),
        layout_(obs_layout_option(obs_layout)),
        env_(SimModel::load(), env_options(k)),
        seed_(seed) {}

  int obs_dim() const { return obs_layout_info(layout_).dim; }

  py::tuple reset(py::object seed, py::object options) {
    if (!seed.is_none()) {
      seed_ = seed.cast<uint64_t>();
      next_episode_ = 0;
    }
    if (!options.is_none()) {
      py::dict o = options.cast<py::dict>();
      for (auto item : o) {
        const std::string key = py::str(item.first);
        if (key != "episode")
          throw std::invalid_argument("reset: unknown option '" + key + "' (known: episode)");
        next_episode_ = item.second.cast<uint64_t>();
      }
    }
    episode_ = next_episode_++;
    Rng rng = episode_rng(seed_, episode_);
    env_.reset(sample_episode(dataset_, rng));
    obs_state_reset(&obs_state_);
    started_ = true;
    return py::make_tuple(observe(), info());
  }

  py::tuple step(py::handle action) {
    if (!started_) throw std::logic_error("ReachEnv.step before reset()");
    const auto a = as_float32(action, "action");
    require_vector(a, "action", kActionDim);
    require_finite(a.data(), kActionDim, "action");
    float clipped[kActionDim];
    double command[kActionDim];
    for (int j = 0; j < kActionDim; ++j) {
      clipped[j] = std::clamp(a.data()[j], -1.0f, 1.0f);
      command[j] = clipped[j];
    }
    const StepResult r = env_.step_action(command);  // throws after the episode's end
    obs_state_record_action(&obs_state_, clipped);
    const bool truncated = r.outcome == Outcome::kTimeout;
    const bool terminated = r.outcome != Outcome::kRunning && !truncated;
    return py::make_tuple(observe(), r.reward, terminated, truncated, info());
  }

  // The raw inputs the controller sees this cycle (what Policy.controller() steps from).
  py::dict inputs() const {
    const RawInputs& in = env_.inputs();
    py::dict d;
    d["q"] = float_array(in.q, {ur5e::kNumJoints});
    d["target"] = float_array(in.target, {3});
    d["obstacle_centre"] = float_array(in.obstacle_centre, {3});
    d["obstacle_radius"] = in.obstacle_radius;
    d["obstacle_age"] = in.obstacle_age;
    d["obstacle_new"] = in.obstacle_new;
    return d;
  }

  py::dict state() const {
    py::dict d;
    d["ee"] = double_array(env_.ee_position(), {3});
    d["obstacle"] = double_array(env_.obstacle_position(), {3});
    d["target"] = double_array(env_.episode().target, {3});
    d["obstacle_radius"] = env_.episode().obstacle_radius;
    double q[ur5e::kNumJoints];
    env_.sim().joint_positions(q);
    d["q"] = double_array(q, {ur5e::kNumJoints});
    return d;
  }

 private:
  py::array_t<float> observe() {
    py::array_t<float> obs(static_cast<py::ssize_t>(obs_dim()));
    FkResult<float> fk;
    build_observation(layout_, env_.inputs(), &obs_state_, obs.mutable_data(), &fk);
    return obs;
  }

  py::dict info() const {
    py::dict d;
    d[cached_str("outcome")] = cached_str(outcome_name(env_.outcome()));
    d[cached_str("clearance")] = py::float_(env_.min_clearance());
    d[cached_str("steps")] = py::int_(env_.steps());
    d[cached_str("seed")] = py::int_(seed_);
    d[cached_str("episode")] = py::int_(episode_);
    if (const ContactReport* c = env_.contact())
      d[cached_str("contact")] = json_value(contact_report_json(*c));
    return d;
  }

  Dataset dataset_;
  ObsLayout layout_;
  ReachEnv env_;
  ObsState obs_state_{};
  uint64_t seed_;
  uint64_t next_episode_ = 0;
  uint64_t episode_ = 0;
  bool started_ = false;
};

}  // namespace

void bind_reach_env(py::module_& m) {
  py::class_<PyReachEnv>(m, "ReachEnv")
      .def(py::init([](const std::string& dataset, const std::string& obs_layout,
                       const std::string& perception, uint64_t seed, bool obstacle,
                       bool observation_noise, bool action_noise) {
             EnvKeywords k;
             k.obstacle = obstacle;
             k.observation_noise = observation_noise;
             k.action_noise = action_noise;
             k.perception = perception;
             return std::make_unique<PyReachEnv>(dataset, obs_layout, k, seed);
           }),
           py::arg("dataset"), py::arg("obs_layout"), py::arg("perception"), py::arg("seed"),
           py::arg("obstacle"), py::arg("observation_noise"), py::arg("action_noise"))
      .def("reset", &PyReachEnv::reset, py::arg("seed") = py::none(),
           py::arg("options") = py::none())
      .def("step", &PyReachEnv::step, py::arg("action"))
      .def("raw_inputs", &PyReachEnv::inputs)
      .def("true_state", &PyReachEnv::state)
      .def_property_readonly("obs_dim", &PyReachEnv::obs_dim);
}

}  // namespace evade::python
