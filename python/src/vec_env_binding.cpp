// VecEnv: train/sim's VecEnv on its own ThreadPool, stepped with the GIL released. Autoreset as
// gymnasium's vector environments (0.29, same-step): an environment whose episode ended is reset
// in the same step; its last observation is in info["final_observation"] where
// info["_final_observation"] is set. Row i's episode k is episode_rng(seed, i << 32 | k).
#include <memory>

#include "array_conversion.hpp"
#include "bindings.hpp"
#include "env_options.hpp"
#include "sim/vec_env.hpp"

namespace evade::python {

namespace {

class PyVecEnv {
 public:
  PyVecEnv(int num_envs, const std::string& dataset, const std::string& obs_layout,
           const EnvKeywords& k, uint64_t seed, int threads)
      : model_(SimModel::load()), pool_(threads) {
    if (threads < 1)
      throw std::invalid_argument("threads must be >= 1, got " + std::to_string(threads));
    options_.num_envs = num_envs;
    options_.seed = seed;
    options_.dataset = dataset_option(dataset);
    options_.layout = obs_layout_option(obs_layout);
    options_.env = env_options(k);
    make(seed);
  }

  int size() const { return options_.num_envs; }
  int obs_dim() const { return obs_layout_info(options_.layout).dim; }
  uint64_t seed() const { return options_.seed; }

  // Restarts every environment's episode stream (of the new seed, if given).
  py::tuple reset(py::object seed) {
    if (!seed.is_none()) options_.seed = seed.cast<uint64_t>();
    {
      py::gil_scoped_release release;
      make(options_.seed);
    }
    py::dict info;
    return py::make_tuple(observations(), info);
  }

  py::tuple step(py::handle actions) {
    const auto a = as_float32(actions, "actions");
    if (a.ndim() != 2 || a.shape(0) != size() || a.shape(1) != kActionDim)
      throw py::value_error("actions: shape " + shape_text(a) + ", expected (" +
                            std::to_string(size()) + ", " + std::to_string(kActionDim) + ")");
    require_finite(a.data(), a.size(), "actions");
    {
      py::gil_scoped_release release;
      env_->step(a.data());
    }
    const int n = size();
    py::array_t<float> rewards(n);
    py::array_t<bool> terminated(n), truncated(n);
    py::array_t<int> episode_steps(n);
    py::array_t<double> episode_return(n);
    py::list outcome;
    for (int i = 0; i < n; ++i) {
      const bool done = env_->dones()[i] != 0;
      rewards.mutable_data()[i] = env_->rewards()[i];
      truncated.mutable_data()[i] = env_->truncations()[i] != 0;
      terminated.mutable_data()[i] = done && env_->truncations()[i] == 0;
      const EpisodeEnd& end = env_->episode_end(i);
      episode_steps.mutable_data()[i] = done ? end.steps : 0;
      episode_return.mutable_data()[i] = done ? end.episode_return : 0.0;
      outcome.append(done ? outcome_name(end.outcome) : outcome_name(Outcome::kRunning));
    }
    py::array_t<bool> final_mask(n);
    for (int i = 0; i < n; ++i) final_mask.mutable_data()[i] = env_->dones()[i] != 0;
    py::dict info;
    info["final_observation"] = float_array(env_->final_observations(), {n, obs_dim()});
    info["_final_observation"] = final_mask;
    info["outcome"] = outcome;
    info["episode_steps"] = episode_steps;
    info["episode_return"] = episode_return;
    return py::make_tuple(observations(), rewards, terminated, truncated, info);
  }

  long total_steps() const { return env_->total_steps(); }

 private:
  void make(uint64_t seed) {
    options_.seed = seed;
    env_ = std::make_unique<VecEnv>(model_, options_, &pool_);
  }

  py::array_t<float> observations() const {
    return float_array(env_->observations(), {size(), obs_dim()});
  }

  std::shared_ptr<const SimModel> model_;
  ThreadPool pool_;
  VecEnvOptions options_;
  std::unique_ptr<VecEnv> env_;
};

}  // namespace

void bind_vec_env(py::module_& m) {
  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init([](int num_envs, const std::string& dataset, const std::string& obs_layout,
                       const std::string& perception, uint64_t seed, int threads, bool obstacle,
                       bool observation_noise, bool action_noise) {
             EnvKeywords k;
             k.obstacle = obstacle;
             k.observation_noise = observation_noise;
             k.action_noise = action_noise;
             k.perception = perception;
             return std::make_unique<PyVecEnv>(num_envs, dataset, obs_layout, k, seed, threads);
           }),
           py::arg("num_envs"), py::arg("dataset"), py::arg("obs_layout"), py::arg("perception"),
           py::arg("seed"), py::arg("threads"), py::arg("obstacle"), py::arg("observation_noise"),
           py::arg("action_noise"))
      .def("reset", &PyVecEnv::reset, py::arg("seed") = py::none())
      .def("step", &PyVecEnv::step, py::arg("actions"))
      .def_property_readonly("num_envs", &PyVecEnv::size)
      .def_property_readonly("obs_dim", &PyVecEnv::obs_dim)
      .def_property_readonly("seed", &PyVecEnv::seed)
      .def_property_readonly("total_steps", &PyVecEnv::total_steps);
}

}  // namespace evade::python
