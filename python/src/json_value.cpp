#include "json_value.hpp"

namespace evade::python {

pybind11::object json_value(const nlohmann::json& j) {
  return pybind11::module_::import("json").attr("loads")(j.dump());
}

}  // namespace evade::python
