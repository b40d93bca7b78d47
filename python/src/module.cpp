// evade._evade: the native half of the Python package (python/evade/__init__.py wraps it).
// C++ exceptions surface with their message unchanged: std::invalid_argument as ValueError,
// every other std::exception as RuntimeError (pybind11's standard translation).
#include "bindings.hpp"
#include "evade/build_info.hpp"
#include "evade/runtime/benchmark_spec.hpp"

PYBIND11_MODULE(_evade, m) {
  m.doc() = "evade native bindings (use the evade package, not this module)";
  m.attr("git_commit") = evade::build_info::kGitCommit;
  m.attr("benchmark_version") = evade::spec::kBenchmarkVersion;
  m.attr("max_steps") = evade::spec::kMaxSteps;
  m.attr("eval_seed_base") = evade::spec::kEvalSeedBase;
  m.attr("action_scale") = evade::spec::kActionScale;
  evade::python::bind_reach_env(m);
  evade::python::bind_vec_env(m);
  evade::python::bind_policy(m);
  evade::python::bind_evaluate(m);
  evade::python::bind_tools(m);
  evade::python::bind_actor_file(m);
}
