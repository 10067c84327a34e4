// Python bindings of the intervals file: reading and writing, tracks as lists and as NumPy
// columns, belief blocks as arrays, and timeline charts as PNG bytes or files.
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/timeline/timeline.hpp"

namespace maherp::python {
namespace {

using runtime::intervals_file;

std::string fspath(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

intervals_file from_read(runtime::result<intervals_file> r, const std::string& source) {
  if (!r) raise_problems(source, r);
  return std::move(*r.value);
}

const runtime::track& find_track(const intervals_file& f, const std::optional<std::string>& name) {
  if (f.tracks.empty()) throw py::key_error("the intervals file has no track");
  if (!name) return f.tracks.front();
  for (const auto& t : f.tracks)
    if (t.name == *name) return t;
  std::string names;
  for (const auto& t : f.tracks) names += (names.empty() ? "" : ", ") + t.name;
  throw py::key_error(fmt::format("no track '{}' (tracks: {})", *name, names));
}

timeline::render_options render_options(int width, std::optional<double> from, std::optional<double> to,
                                        std::optional<double> row_seconds, bool wrap,
                                        std::optional<std::vector<std::string>> tracks,
                                        std::optional<std::string> title, bool beliefs, bool legend) {
  timeline::render_options o;
  o.width = width;
  o.from = from;
  o.to = to;
  o.row_seconds = row_seconds;
  o.wrap = wrap;
  if (tracks) o.tracks = *tracks;
  o.title = title;
  o.beliefs = beliefs;
  o.legend = legend;
  return o;
}

std::string render_png(const intervals_file& f, const timeline::render_options& o) {
  validate_or_raise(f, "the intervals");
  timeline::result<std::string> png;
  {
    py::gil_scoped_release release;
    png = timeline::render_timeline(f, o);
  }
  if (!png) throw py::value_error(png.error());
  return std::move(*png.value);
}

}  // namespace

void bind_intervals(py::module_& m) {
  py::class_<runtime::interval>(m, "Interval", "One labelled interval on samples [start, end).")
      .def(py::init([](std::string label, std::int64_t start, std::int64_t end, int level,
                       std::optional<std::string> stream, double confidence) {
             return runtime::interval{std::move(label), level, std::move(stream), start, end, confidence};
           }),
           py::arg("label"), py::arg("start"), py::arg("end"), py::arg("level") = 0,
           py::arg("stream") = py::none(), py::arg("confidence") = 1.0)
      .def_readwrite("label", &runtime::interval::label)
      .def_readwrite("level", &runtime::interval::level)
      .def_readwrite("stream", &runtime::interval::stream)
      .def_readwrite("start", &runtime::interval::start)
      .def_readwrite("end", &runtime::interval::end)
      .def_readwrite("confidence", &runtime::interval::confidence)
      .def("__eq__", [](const runtime::interval& a, const runtime::interval& b) { return a == b; },
           py::is_operator())
      .def("__repr__", [](const runtime::interval& i) {
        return fmt::format("Interval({:?}, {}, {}, level={}, stream={}, confidence={})", i.label,
                           i.start, i.end, i.level,
                           i.stream ? fmt::format("{:?}", *i.stream) : std::string("None"),
                           i.confidence);
      });

  py::class_<intervals_file>(m, "Intervals",
                             "An intervals file (maherp.intervals): tracks of labelled intervals "
                             "and belief blocks (docs/intervals.md).")
      .def(py::init([](std::string task, double dt, std::optional<std::vector<std::string>> labels) {
             if (!(dt > 0) || !std::isfinite(dt)) throw py::value_error("dt must be a positive number of seconds");
             intervals_file f;
             f.task = std::move(task);
             f.dt = dt;
             f.labels = std::move(labels);
             return f;
           }),
           py::arg("task"), py::arg("dt"), py::arg("labels") = py::none())
      .def_static(
          "read",
          [](py::handle path) {
            const std::string p = fspath(path);
            runtime::result<intervals_file> r;
            {
              py::gil_scoped_release release;
              r = runtime::read_intervals_file(p);
            }
            return from_read(std::move(r), p);
          },
          py::arg("path"))
      .def_static(
          "from_json", [](const std::string& text) { return from_read(runtime::parse_intervals(text), "<json>"); },
          py::arg("text"))
      .def("to_json", [](const intervals_file& f) {
        validate_or_raise(f, "the intervals");
        return runtime::write_intervals(f);
      }, "The deterministic JSON text (validated first).")
      .def("write", [](const intervals_file& f, py::handle path) {
        validate_or_raise(f, "the intervals");
        if (auto err = runtime::write_file_atomically(fspath(path), runtime::write_intervals(f)))
          raise_io_error(*err);
      }, py::arg("path"), "Writes the file atomically (validated first).")
      .def("__eq__", [](const intervals_file& a, const intervals_file& b) { return a == b; }, py::is_operator())
      .def_readwrite("task", &intervals_file::task)
      .def_readwrite("dt", &intervals_file::dt)
      .def_readwrite("labels", &intervals_file::labels)
      .def_property_readonly("track_names", [](const intervals_file& f) {
        std::vector<std::string> v;
        for (const auto& t : f.tracks) v.push_back(t.name);
        return v;
      })
      .def("track", [](const intervals_file& f, std::optional<std::string> name) {
        return find_track(f, name).intervals;
      }, py::arg("name") = py::none(), "The intervals of a track (default: the first), as a list.")
      .def("columns", [](const intervals_file& f, std::optional<std::string> name) {
        const auto& t = find_track(f, name);
        const auto n = static_cast<py::ssize_t>(t.intervals.size());
        py::array_t<std::int32_t> level(n);
        py::array_t<std::int64_t> start(n), end(n);
        py::array_t<double> confidence(n);
        py::list label, stream;
        for (py::ssize_t i = 0; i < n; ++i) {
          const auto& iv = t.intervals[static_cast<std::size_t>(i)];
          label.append(iv.label);
          stream.append(iv.stream.value_or(""));
          level.mutable_at(i) = iv.level;
          start.mutable_at(i) = iv.start;
          end.mutable_at(i) = iv.end;
          confidence.mutable_at(i) = iv.confidence;
        }
        auto np_array = py::module_::import("numpy").attr("array");
        py::dict d;
        d["label"] = np_array(label, py::arg("dtype") = "U");
        d["level"] = level;
        d["stream"] = np_array(stream, py::arg("dtype") = "U");
        d["start"] = start;
        d["end"] = end;
        d["confidence"] = confidence;
        return d;
      }, py::arg("name") = py::none(),
         "A track as a table of NumPy columns: label and stream (str; '' for a composite), level, "
         "start, end (samples) and confidence.")
      .def("add_track", [](intervals_file& f, const std::string& name,
                           std::vector<runtime::interval> intervals, std::optional<std::size_t> index) {
        for (const auto& t : f.tracks)
          if (t.name == name) throw py::value_error(fmt::format("there is a track '{}' already", name));
        runtime::track t{name, std::move(intervals)};
        const std::size_t at = index ? std::min(*index, f.tracks.size()) : f.tracks.size();
        f.tracks.insert(f.tracks.begin() + static_cast<std::ptrdiff_t>(at), std::move(t));
      }, py::arg("name"), py::arg("intervals"), py::arg("index") = py::none(),
         "Adds a track (at `index`, default last); e.g. another file's track(...) under a new name.")
      .def("remove_track", [](intervals_file& f, const std::string& name) {
        for (auto it = f.tracks.begin(); it != f.tracks.end(); ++it)
          if (it->name == name) {
            f.tracks.erase(it);
            return;
          }
        throw py::key_error(fmt::format("no track '{}'", name));
      }, py::arg("name"))
      .def_property_readonly("beliefs", [](const intervals_file& f) {
        py::list out;
        for (const auto& b : f.belief_sets) {
          py::dict d;
          d["track"] = b.track;
          d["stream"] = b.stream;
          d["level"] = b.level;
          d["labels"] = b.labels;
          d["start"] = b.start;
          d["values"] = to_array(b.values, static_cast<py::ssize_t>(b.rows()),
                                 static_cast<py::ssize_t>(b.labels.size()));
          out.append(d);
        }
        return out;
      }, "The belief blocks: track, stream or level, labels, start and values [rows, labels].")
      .def("label_order", [](const intervals_file& f) { return runtime::label_order(f); })
      .def("validate", [](const intervals_file& f) { validate_or_raise(f, "the intervals"); },
           "Raises FormatError naming the first broken rule, if any.")
      .def(
          "render",
          [](const intervals_file& f, py::object path, int width, std::optional<double> from,
             std::optional<double> to, std::optional<double> row_seconds, bool wrap,
             std::optional<std::vector<std::string>> tracks, std::optional<std::string> title,
             bool beliefs, bool legend) -> py::object {
            auto png = render_png(f, render_options(width, from, to, row_seconds, wrap, tracks, title,
                                                    beliefs, legend));
            if (path.is_none()) return py::bytes(png);
            if (auto err = runtime::write_file_atomically(fspath(path), png)) raise_io_error(*err);
            return py::none();
          },
          py::arg("path") = py::none(), py::kw_only(), py::arg("width") = 1600,
          py::arg("from_") = py::none(), py::arg("to") = py::none(),
          py::arg("row_seconds") = py::none(), py::arg("wrap") = true,
          py::arg("tracks") = py::none(), py::arg("title") = py::none(), py::arg("beliefs") = true,
          py::arg("legend") = true,
          "The timeline chart (what `maherp render` draws): PNG bytes, or written atomically to "
          "`path` (then None). Times in seconds.")
      .def("_repr_png_", [](const intervals_file& f) {
        return py::bytes(render_png(f, timeline::render_options{}));
      })
      .def("__repr__", [](const intervals_file& f) {
        std::string tracks;
        for (const auto& t : f.tracks)
          tracks += fmt::format("{}{} ({})", tracks.empty() ? "" : ", ", t.name, t.intervals.size());
        return fmt::format("<Intervals '{}': tracks {}; {} belief blocks; dt={}>", f.task,
                           tracks.empty() ? "none" : tracks, f.belief_sets.size(), f.dt);
      });
}

}  // namespace maherp::python
