// evaluate: the benchmark protocol of `evade eval` (train/eval/evaluator.hpp) for a controller
// spec, exactly as the CLI builds it (make_eval_controller), or for a Python callable
// (PythonController). The result is the JSON document `evade eval --json` writes
// (eval_report_json), as the dict json.load reads from that file. The GIL is released while the
// evaluator runs; a callable takes it for each call.
#include "bindings.hpp"
#include "env_options.hpp"
#include "eval/eval_json.hpp"
#include "json_value.hpp"
#include "python_controller.hpp"

namespace evade::python {

namespace {

EvalOptions eval_options(const std::string& dataset, int seeds, int episodes, uint64_t seed_base,
                         int threads, const EnvKeywords& k, const std::string& faults) {
  EvalOptions o;
  o.dataset = dataset_option(dataset);
  o.seeds = seeds;
  o.episodes = episodes;
  o.seed_base = seed_base;
  o.threads = threads;
  o.env = env_options(k);
  if (!faults.empty()) o.faults = parse_faults(faults);
  return o;
}

py::object run(const EvalController& controller, const std::string& name, const EvalOptions& o) {
  EvalReport report;
  {
    py::gil_scoped_release release;
    report = evaluate(controller.factory, o, SimModel::load());
  }
  return json_value(eval_report_json(report, name, controller));
}

}  // namespace

void bind_evaluate(py::module_& m) {
  m.def(
      "evaluate_spec",
      [](const std::string& spec, const std::string& dataset, int seeds, int episodes,
         uint64_t seed_base, int threads, bool obstacle, bool noise, const std::string& perception,
         const std::string& faults) {
        EnvKeywords k;
        k.obstacle = obstacle;
        k.observation_noise = k.action_noise = noise;
        k.perception = perception;
        const EvalOptions o = eval_options(dataset, seeds, episodes, seed_base, threads, k, faults);
        check_faults_supported(spec, o.faults);  // as evade eval
        return run(make_eval_controller(spec, o.env.perception), spec, o);
      },
      py::arg("spec"), py::arg("dataset"), py::arg("seeds"), py::arg("episodes"),
      py::arg("seed_base"), py::arg("threads"), py::arg("obstacle"), py::arg("noise"),
      py::arg("perception"), py::arg("faults"));
  m.def(
      "evaluate_callable",
      [](py::object fn, const std::string& name, const std::string& obs_layout,
         const std::string& dataset, int seeds, int episodes, uint64_t seed_base, int threads,
         bool obstacle, bool noise, const std::string& perception, const std::string& faults) {
        EnvKeywords k;
        k.obstacle = obstacle;
        k.observation_noise = k.action_noise = noise;
        k.perception = perception;
        const EvalOptions o = eval_options(dataset, seeds, episodes, seed_base, threads, k, faults);
        const ObsLayout layout = obs_layout_option(obs_layout);
        EvalController controller;
        controller.factory = [fn, layout]() -> std::unique_ptr<Controller> {
          py::gil_scoped_acquire gil;  // copying the callable's reference
          return std::make_unique<PythonController>(fn, layout);
        };
        return run(controller, name, o);
      },
      py::arg("fn"), py::arg("name"), py::arg("obs_layout"), py::arg("dataset"), py::arg("seeds"),
      py::arg("episodes"), py::arg("seed_base"), py::arg("threads"), py::arg("obstacle"),
      py::arg("noise"), py::arg("perception"), py::arg("faults"));
}

}  // namespace evade::python
