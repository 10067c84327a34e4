// Shared pieces of the Python bindings: the exception types, NumPy argument checks and the
// conversions every binding file uses.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "maherp/runtime/intervals.hpp"
#include "maherp/runtime/tables.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::python {

namespace py = pybind11;

// The Python exception classes, created once at import (module.cpp).
struct exception_types {
  PyObject* error = nullptr;         // maherp.Error(Exception)
  PyObject* task_error = nullptr;    // maherp.TaskError(Error, ValueError): a task with errors
  PyObject* format_error = nullptr;  // maherp.FormatError(Error, ValueError): a bad file
};
exception_types& exceptions();

// Raises `type(message)` with extra attributes set on the instance.
[[noreturn]] void raise_with(PyObject* type, const std::string& message,
                             const std::vector<std::pair<const char*, py::object>>& attributes);

// A FormatError for a file or text that did not load: the message "SOURCE: at LOCATION: reason"
// (the first problem), attributes source, location, reason and problems [(location, reason)].
[[noreturn]] void raise_format_error(const std::string& source,
                                     const std::vector<std::pair<std::string, std::string>>& problems);

// An OSError (FileNotFoundError where it applies) for a file that could not be read.
[[noreturn]] void raise_io_error(const std::string& message);

// What a reader of the runtime found wrong, raised the one way: an OSError when the input could
// not be read at all, else a FormatError whose problems are (location, reason) pairs, the
// location a JSON pointer or "LINE:COLUMN" for a text file.
[[noreturn]] void raise_problems(const std::string& source,
                                 const std::vector<runtime::problem>& problems, bool io_error);
template <class T>
[[noreturn]] void raise_problems(const std::string& source, const runtime::result<T>& r) {
  raise_problems(source, r.problems, r.io_error);
}

// "(T, 9)" from a shape with -1 standing for a named free dimension.
std::string shape_text(const std::vector<py::ssize_t>& shape, const std::vector<std::string>& names);

// Checks that `obj` is a floating-point array (or something NumPy turns into one) of the given
// shape (-1: any size, shown by its name) and returns it C-contiguous with element type T.
// Anything else is a ValueError naming the expected shape and what was given.
template <class T>
py::array_t<T, py::array::c_style> float_array(py::handle obj, std::string_view what,
                                               const std::vector<py::ssize_t>& shape,
                                               const std::vector<std::string>& names);

// The tables shared between a Python Tables object and everything built from it (a filter keeps a
// pointer to its tables, so they must live as long as the filter).
using shared_tables = std::shared_ptr<runtime::tables>;

// A validated intervals file, or a FormatError naming the first broken rule.
void validate_or_raise(const runtime::intervals_file& f, const std::string& what);

// Python lists of strings and NumPy arrays copied from vectors.
template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
template <class T>
py::array_t<T> to_array(const std::vector<T>& v, py::ssize_t rows, py::ssize_t columns) {
  py::array_t<T> a({rows, columns});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// What each binding file adds to the module.
void bind_task(py::module_& m);
void bind_tables(py::module_& m);
void bind_intervals(py::module_& m);
void bind_filter(py::module_& m);
void bind_models(py::module_& m);

}  // namespace maherp::python
