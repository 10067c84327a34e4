// Python bindings of the front end: maherp.check and maherp.compile, and their Diagnostic type.
#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "maherp/compiler/check.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/read_file.hpp"

namespace maherp::python {
namespace {

// A located position: 1-based line and byte column.
struct location {
  std::uint32_t line = 0, column = 0;
};

struct py_note {
  std::string message;
  std::optional<location> start, end;  // none when the note has no location
};

// One diagnostic with its positions resolved (what `maherp check --json` prints).
struct py_diagnostic {
  std::string severity, code, message, file;
  location start, end;  // end: the position one past the span
  std::vector<py_note> notes;
  std::string text;     // the text rendering, source line and caret included

  std::string headline() const {
    return fmt::format("{}:{}:{}: {}[{}]: {}", file, start.line, start.column, severity, code,
                       message);
  }
};

std::string severity_name(grammar::severity s) {
  switch (s) {
    case grammar::severity::error: return "error";
    case grammar::severity::warning: return "warning";
    case grammar::severity::note: return "note";
  }
  return "error";
}

location position(const grammar::source_file& src, std::uint32_t offset) {
  auto p = src.position_of(offset);
  return {p.line, p.column};
}

py_diagnostic convert(const grammar::source_manager& sources, const grammar::diagnostic& d) {
  const auto& src = sources.get(d.where.file);
  py_diagnostic out;
  out.severity = severity_name(d.level);
  out.code = d.code;
  out.message = d.message;
  out.file = src.name();
  out.start = position(src, d.where.begin);
  out.end = position(src, d.where.end);
  for (const auto& n : d.notes) {
    py_note pn{n.message, std::nullopt, std::nullopt};
    if (n.has_location) {
      const auto& nsrc = sources.get(n.where.file);
      pn.start = position(nsrc, n.where.begin);
      pn.end = position(nsrc, n.where.end);
    }
    out.notes.push_back(std::move(pn));
  }
  std::ostringstream os;
  grammar::render_text(os, sources, {d});
  out.text = os.str();
  return out;
}

// What a task argument names: a file (a path-like, or a str without '{' and newline: every task
// has a body in braces) or the task's text itself.
struct task_source {
  std::string name, text;
  std::filesystem::path dir;
};

task_source read_task(py::handle source, const std::optional<std::string>& name) {
  py::module_ os = py::module_::import("os");
  bool is_path = py::isinstance(source, os.attr("PathLike"));
  std::string text;
  if (!is_path) {
    if (!py::isinstance<py::str>(source))
      throw py::type_error("a task is given as a path (str or os.PathLike) or as its text (str)");
    text = source.cast<std::string>();
    is_path = text.find('{') == std::string::npos && text.find('\n') == std::string::npos;
  }
  if (is_path) {
    const std::string path = py::str(os.attr("fspath")(source)).cast<std::string>();
    auto file = runtime::read_file(path);
    if (!file) raise_io_error(file.error());
    task_source t{name.value_or(path), std::move(*file.value),
                  std::filesystem::path(path).parent_path()};
    if (t.dir.empty()) t.dir = ".";
    return t;
  }
  return {name.value_or("<text>"), std::move(text), "."};
}

struct front_end {
  grammar::source_manager sources;
  grammar::diagnostic_sink sink;
  std::optional<compiler::front_end_result> result;
  const grammar::source_file* src = nullptr;
};

void run_front_end(front_end& fe, task_source& t, bool consistency, std::uint64_t max_nodes,
                   const std::optional<std::string>& task_dir) {
  fe.src = &fe.sources.add(t.name, std::move(t.text));
  compiler::check_options opts;
  opts.task_dir = task_dir ? std::filesystem::path(*task_dir) : t.dir;
  opts.consistency = consistency;
  opts.budget.search_nodes = max_nodes;
  py::gil_scoped_release release;
  fe.result = compiler::parse_and_check(*fe.src, fe.sink, opts);
}

std::vector<py_diagnostic> diagnostics_of(const front_end& fe) {
  std::vector<py_diagnostic> out;
  for (const auto& d : fe.sink.sorted()) out.push_back(convert(fe.sources, d));
  return out;
}

[[noreturn]] void raise_task_error(const std::vector<py_diagnostic>& ds, std::size_t suppressed) {
  std::string message = "the task has errors";
  std::size_t errors = 0;
  for (const auto& d : ds) errors += d.severity == "error" ? 1 : 0;
  for (const auto& d : ds) {
    if (d.severity != "error") continue;
    message = d.headline();
    if (errors + suppressed > 1) message += fmt::format(" (and {} more errors)", errors + suppressed - 1);
    break;
  }
  raise_with(exceptions().task_error, message, {{"diagnostics", py::cast(ds)}});
}

}  // namespace

void bind_task(py::module_& m) {
  py::class_<location>(m, "Position", "A 1-based line and byte column in a task file.")
      .def_readonly("line", &location::line)
      .def_readonly("column", &location::column)
      .def("__iter__", [](const location& l) { return py::iter(py::make_tuple(l.line, l.column)); })
      .def("__eq__", [](const location& a, py::object b) {
        return py::make_tuple(a.line, a.column).equal(py::tuple(b));
      })
      .def("__repr__", [](const location& l) { return fmt::format("Position({}, {})", l.line, l.column); });

  py::class_<py_note>(m, "Note", "A note of a diagnostic; start and end are None without a location.")
      .def_readonly("message", &py_note::message)
      .def_readonly("start", &py_note::start)
      .def_readonly("end", &py_note::end)
      .def_property_readonly("line", [](const py_note& n) -> py::object {
        return n.start ? py::cast(n.start->line) : py::none();
      })
      .def_property_readonly("column", [](const py_note& n) -> py::object {
        return n.start ? py::cast(n.start->column) : py::none();
      })
      .def("__repr__", [](const py_note& n) { return fmt::format("Note({:?})", n.message); });

  py::class_<py_diagnostic>(m, "Diagnostic",
                            "A located problem in a task: severity, stable code, message, span "
                            "(line, column, end) and notes.")
      .def_readonly("severity", &py_diagnostic::severity)
      .def_readonly("code", &py_diagnostic::code)
      .def_readonly("message", &py_diagnostic::message)
      .def_readonly("file", &py_diagnostic::file)
      .def_property_readonly("line", [](const py_diagnostic& d) { return d.start.line; })
      .def_property_readonly("column", [](const py_diagnostic& d) { return d.start.column; })
      .def_readonly("start", &py_diagnostic::start)
      .def_readonly("end", &py_diagnostic::end)
      .def_readonly("notes", &py_diagnostic::notes)
      .def_readonly("text", &py_diagnostic::text)
      .def("__str__", &py_diagnostic::headline)
      .def("__repr__", [](const py_diagnostic& d) {
        return fmt::format("<Diagnostic {}>", d.headline());
      });

  m.def(
      "check",
      [](py::handle task, std::optional<std::string> name, bool consistency, std::uint64_t max_nodes,
         std::optional<std::string> task_dir) {
        auto t = read_task(task, name);
        front_end fe;
        run_front_end(fe, t, consistency, max_nodes, task_dir);
        return diagnostics_of(fe);
      },
      py::arg("task"), py::kw_only(), py::arg("name") = py::none(), py::arg("consistency") = true,
      py::arg("max_nodes") = 200000, py::arg("task_dir") = py::none(),
      "Parses and checks a task (a path, or the task's text) and returns every diagnostic, "
      "sorted by position.");

  m.def(
      "compile",
      [](py::handle task, std::optional<std::string> name, std::uint64_t max_nodes,
         std::optional<std::string> task_dir) {
        auto t = read_task(task, name);
        front_end fe;
        run_front_end(fe, t, true, max_nodes, task_dir);
        std::optional<runtime::tables> tables;
        if (fe.result->checked && !fe.sink.has_errors()) {
          compiler::lower_options lo{fe.src->name(), fe.src->text()};
          py::gil_scoped_release release;
          tables = compiler::lower(*fe.result->checked, lo, fe.sink);
        }
        if (fe.sink.has_errors() || !tables) raise_task_error(diagnostics_of(fe), fe.sink.suppressed());
        return std::make_shared<runtime::tables>(std::move(*tables));
      },
      py::arg("task"), py::kw_only(), py::arg("name") = py::none(), py::arg("max_nodes") = 200000,
      py::arg("task_dir") = py::none(),
      "Checks a task and lowers it to runtime tables; a task with errors raises TaskError "
      "(its .diagnostics hold every diagnostic).");
}

}  // namespace maherp::python
