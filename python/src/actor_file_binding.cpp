// write_actor / read_actor: an actor's tensors under Stable-Baselines3's SAC names as an evade
// policy.safetensors. Writing goes through policy_from_safetensors, the reader every model file
// passes, so a refused name, shape or value gets the reader's message (as ValueError) and nothing
// is written; write_policy_model_atomic then adds the metadata and the content hash.
#include <map>

#include <pybind11/stl.h>

#include "array_conversion.hpp"
#include "bindings.hpp"
#include "evade/model_file/policy_model.hpp"

namespace evade::python {

namespace {

void write_actor(const py::dict& tensors, const std::map<std::string, std::string>& metadata,
                 const std::string& path) {
  SafetensorsFile file;
  file.metadata = metadata;
  for (auto item : tensors) {
    Tensor t;
    t.name = py::str(item.first);
    const bool is_array = py::isinstance<py::array>(item.second);
    const py::array a = is_array ? py::reinterpret_borrow<py::array>(item.second) : py::array();
    if (!is_array || a.dtype().kind() != 'f' || a.dtype().itemsize() != 4)
      throw py::value_error("tensor '" + t.name + "': expected a float32 array, got " +
                            (is_array ? "dtype " + dtype_name(a)
                                      : py::str(py::type::of(item.second)).cast<std::string>()));
    const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    for (py::ssize_t d = 0; d < c.ndim(); ++d) t.shape.push_back(c.shape(d));
    t.values.assign(c.data(), c.data() + c.size());
    file.tensors.push_back(std::move(t));
  }
  PolicyModel model;
  try {
    model = policy_from_safetensors(file, path);
  } catch (const ModelFileError& e) {
    throw py::value_error(e.what());
  }
  write_policy_model_atomic(path, model);
}

py::dict read_actor(const std::string& path) {
  read_policy_model(path);  // a valid evade model file, or the reader's message
  const SafetensorsFile file = read_safetensors(path);
  py::dict out;
  for (const Tensor& t : file.tensors) {
    std::vector<py::ssize_t> shape(t.shape.begin(), t.shape.end());
    out[py::str(t.name)] = float_array(t.values.data(), shape);
  }
  return out;
}

}  // namespace

void bind_actor_file(py::module_& m) {
  m.def("write_actor", &write_actor, py::arg("tensors"), py::arg("metadata"), py::arg("path"));
  m.def("read_actor", &read_actor, py::arg("path"));
}

}  // namespace evade::python
