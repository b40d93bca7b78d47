#include "array_conversion.hpp"

#include <cmath>
#include <cstring>
#include <unordered_map>

namespace evade::python {

std::string dtype_name(const py::array& a) {
  return a.dtype().attr("name").cast<std::string>();
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array_t<float, py::array::c_style> as_float32(py::handle obj, const std::string& name) {
  using Float32 = py::array_t<float, py::array::c_style>;
  if (Float32::check_(obj)) return py::reinterpret_borrow<Float32>(obj);  // the common case
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    } catch (const py::error_already_set&) {
    }
    if (!a) throw py::value_error(name + ": not a sequence of numbers");
  }
  const py::dtype dt = a.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8))
    throw py::value_error(name + ": dtype " + dtype_name(a) + " not accepted (float32 or float64)");
  return py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
}

void require_vector(const py::array& a, const std::string& name, py::ssize_t n) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(name + ": shape " + shape_text(a) + ", expected (" + std::to_string(n) +
                          ",)");
}

py::ssize_t require_rows(const py::array& a, const std::string& name, py::ssize_t cols,
                         bool* batched) {
  if (a.ndim() == 1 && a.shape(0) == cols) {
    *batched = false;
    return 1;
  }
  if (a.ndim() == 2 && a.shape(1) == cols) {
    *batched = true;
    return a.shape(0);
  }
  throw py::value_error(name + ": shape " + shape_text(a) + ", expected (" + std::to_string(cols) +
                        ",) or (N, " + std::to_string(cols) + ")");
}

void require_finite(const float* values, py::ssize_t count, const std::string& name) {
  for (py::ssize_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i]))
      throw py::value_error(name + "[" + std::to_string(i) +
                            "]: " + (std::isnan(values[i]) ? "nan" : "inf") + " is not finite");
  }
}

py::handle cached_str(const char* text) {
  // Keyed by address: callers pass string literals and the names of C++ tables.
  static std::unordered_map<const char*, PyObject*> cache;  // never freed: lives to exit
  auto [it, inserted] = cache.try_emplace(text, nullptr);
  if (inserted) it->second = py::str(text).release().ptr();
  return it->second;
}

py::array_t<float> float_array(const float* values, std::vector<py::ssize_t> shape) {
  py::array_t<float> a(shape);
  std::memcpy(a.mutable_data(), values, static_cast<size_t>(a.size()) * sizeof(float));
  return a;
}

py::array_t<double> double_array(const double* values, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::memcpy(a.mutable_data(), values, static_cast<size_t>(a.size()) * sizeof(double));
  return a;
}

}  // namespace evade::python
