// numpy in and out: the one place that checks what Python hands the C++ (dtype, shape, finite
// values) and copies C++ buffers into new arrays. Bad input raises ValueError naming the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace evade::python {

namespace py = pybind11;

// obj as a C-contiguous float32 array: float32 as is, float64 rounded to nearest, a nested
// sequence of numbers via numpy. Any other dtype (integers, bool, complex, object) raises
// ValueError("NAME: dtype ... not accepted (float32 or float64)").
py::array_t<float, py::array::c_style> as_float32(py::handle obj, const std::string& name);

// numpy's name of a's dtype: "float32", "int64", "bool", "object".
std::string dtype_name(const py::array& a);
// "(3, 6)", "(6,)", "()".
std::string shape_text(const py::array& a);
// ValueError unless a.ndim() == 1 and a.shape(0) == n: "NAME: shape (..), expected (n,)".
void require_vector(const py::array& a, const std::string& name, py::ssize_t n);
// For (cols,) or (rows, cols): returns the row count and sets *batched; otherwise ValueError.
py::ssize_t require_rows(const py::array& a, const std::string& name, py::ssize_t cols,
                         bool* batched);
// ValueError naming the first NaN or infinite element: "NAME[i]: nan is not finite".
void require_finite(const float* values, py::ssize_t count, const std::string& name);

// A Python str made once and kept for the life of the process (dict keys and enum names on hot
// paths: building them per call would cost more than the C++ step they describe).
// `text` must outlive the process (a literal or a static table's entry); called with the GIL.
py::handle cached_str(const char* text);

// New arrays holding copies.
py::array_t<float> float_array(const float* values, std::vector<py::ssize_t> shape);
py::array_t<double> double_array(const double* values, std::vector<py::ssize_t> shape);

}  // namespace evade::python
