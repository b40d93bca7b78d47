// A nlohmann::json document as the Python value json.loads gives for its text, so a dict from
// the bindings equals what `json.load` reads from the CLI's file.
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace evade::python {

pybind11::object json_value(const nlohmann::json& j);

}  // namespace evade::python
