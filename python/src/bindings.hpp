// The parts of the extension module evade._evade, one per concept; module.cpp calls them in turn.
#pragma once

#include <pybind11/pybind11.h>

namespace evade::python {

namespace py = pybind11;

void bind_reach_env(py::module_& m);   // ReachEnv: one benchmark episode, gymnasium-style
void bind_vec_env(py::module_& m);     // VecEnv: batched stepping on the C++ thread pool
void bind_policy(py::module_& m);      // Policy: a model file run by the reference evaluator
void bind_evaluate(py::module_& m);    // evaluate: the `evade eval` protocol and its JSON
void bind_tools(py::module_& m);       // fk, mjcf, codegen
void bind_actor_file(py::module_& m);  // write / read an SB3-named actor as policy.safetensors

}  // namespace evade::python
