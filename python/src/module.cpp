// The extension module maherp._maherp: exception types, the NumPy argument checks, and the
// registration of every binding file.
#include <fmt/format.h>

#include "common.hpp"

namespace maherp::python {

exception_types& exceptions() {
  static exception_types types;
  return types;
}

void raise_with(PyObject* type, const std::string& message,
                const std::vector<std::pair<const char*, py::object>>& attributes) {
  py::object instance = py::reinterpret_borrow<py::object>(type)(message);
  for (const auto& [name, value] : attributes) instance.attr(name) = value;
  PyErr_SetObject(type, instance.ptr());
  throw py::error_already_set();
}

void raise_format_error(const std::string& source,
                        const std::vector<std::pair<std::string, std::string>>& problems) {
  std::string location, reason = "cannot be read";
  if (!problems.empty()) std::tie(location, reason) = problems.front();
  std::string message = source.empty() ? "" : source + ": ";
  if (!location.empty()) message += "at " + location + ": ";
  message += reason;
  if (problems.size() > 1) message += fmt::format(" (and {} more problems)", problems.size() - 1);
  py::list all;
  for (const auto& [l, r] : problems) all.append(py::make_tuple(l, r));
  raise_with(exceptions().format_error, message,
             {{"source", py::str(source)},
              {"location", py::str(location)},
              {"reason", py::str(reason)},
              {"problems", all}});
}

void raise_problems(const std::string& source, const std::vector<runtime::problem>& problems,
                    bool io_error) {
  if (io_error) raise_io_error(problems.empty() ? source : problems.front().reason);
  std::vector<std::pair<std::string, std::string>> list;
  for (const auto& p : problems) {
    std::string where = p.location;
    if (where.empty() && p.line > 0) where = fmt::format("{}:{}", p.line, p.column);
    list.emplace_back(std::move(where), p.reason);
  }
  raise_format_error(source, list);
}

void raise_io_error(const std::string& message) {
  // The runtime's readers say "cannot open FILE: No such file or directory" and the like.
  PyObject* type = message.find("No such file") != std::string::npos ? PyExc_FileNotFoundError
                                                                     : PyExc_OSError;
  PyErr_SetString(type, message.c_str());
  throw py::error_already_set();
}

std::string shape_text(const std::vector<py::ssize_t>& shape, const std::vector<std::string>& names) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += shape[i] < 0 ? (i < names.size() ? names[i] : "n") : std::to_string(shape[i]);
  }
  return s + (shape.size() == 1 ? ",)" : ")");
}

template <class T>
py::array_t<T, py::array::c_style> float_array(py::handle obj, std::string_view what,
                                               const std::vector<py::ssize_t>& shape,
                                               const std::vector<std::string>& names) {
  const std::string expected = shape_text(shape, names);
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      a = py::module_::import("numpy").attr("asarray")(obj);
    } catch (py::error_already_set&) {
      throw py::value_error(fmt::format("{} must be an array of shape {}", what, expected));
    }
  }
  const char kind = a.dtype().kind();
  if (kind != 'f') {
    throw py::value_error(fmt::format("{} must be a floating-point array of shape {}, not dtype {}",
                                      what, expected, std::string(py::str(a.dtype()))));
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(i) == shape[i];
  if (!ok) {
    std::vector<py::ssize_t> given(a.shape(), a.shape() + a.ndim());
    throw py::value_error(
        fmt::format("{} must have shape {}, not {}", what, expected, shape_text(given, {})));
  }
  // forcecast: float64 to float32 (the predictors' type) is a cast NumPy calls unsafe.
  auto out = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) throw py::value_error(fmt::format("{} cannot be converted to {}", what, sizeof(T) == 4 ? "float32" : "float64"));
  return out;
}

template py::array_t<double, py::array::c_style> float_array<double>(
    py::handle, std::string_view, const std::vector<py::ssize_t>&, const std::vector<std::string>&);
template py::array_t<float, py::array::c_style> float_array<float>(
    py::handle, std::string_view, const std::vector<py::ssize_t>&, const std::vector<std::string>&);

void validate_or_raise(const runtime::intervals_file& f, const std::string& what) {
  auto problems = runtime::validate_intervals(f);
  if (problems.empty()) return;
  std::vector<std::pair<std::string, std::string>> list;
  for (const auto& p : problems) list.emplace_back(p.location, p.reason);
  raise_format_error(what, list);
}

}  // namespace maherp::python

PYBIND11_MODULE(_maherp, m) {
  namespace mp = maherp::python;
  m.doc() = "maherp: the MA-HERP task checker, runtime tables, filter, predictors and charts";
  auto& e = mp::exceptions();
  e.error = PyErr_NewException("maherp.Error", PyExc_Exception, nullptr);
  PyObject* task_bases = PyTuple_Pack(2, e.error, PyExc_ValueError);
  e.task_error = PyErr_NewException("maherp.TaskError", task_bases, nullptr);
  Py_DECREF(task_bases);
  PyObject* format_bases = PyTuple_Pack(2, e.error, PyExc_ValueError);
  e.format_error = PyErr_NewException("maherp.FormatError", format_bases, nullptr);
  Py_DECREF(format_bases);
  // The module holds one reference to each for the life of the process.
  m.attr("Error") = pybind11::handle(e.error);
  m.attr("TaskError") = pybind11::handle(e.task_error);
  m.attr("FormatError") = pybind11::handle(e.format_error);

  mp::bind_task(m);
  mp::bind_tables(m);
  mp::bind_intervals(m);
  mp::bind_filter(m);
  mp::bind_models(m);
}
