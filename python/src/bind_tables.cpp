// Python bindings of the runtime tables: loading and writing (JSON, binary), their contents as
// lists and NumPy arrays, sampling timelines, and synthetic and file evidence.
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/read_file.hpp"
#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_encoding.hpp"

namespace maherp::python {
namespace {

using runtime::tables;

shared_tables from_result(runtime::result<tables> r, const std::string& source) {
  if (!r) raise_problems(source, r);
  return std::make_shared<tables>(std::move(*r.value));
}

py::dict duration_dict(const runtime::duration_table& d) {
  py::dict out;
  out["min"] = d.min;
  out["max"] = d.max;
  out["pmf"] = to_array(d.pmf);
  out["survival"] = to_array(d.survival);
  out["hazard"] = to_array(d.hazard);
  return out;
}

py::list relation_names(runtime::relation_mask mask) {
  py::list out;
  for (int k = 0; k < runtime::relation_count; ++k)
    if (mask & (1u << k)) out.append(std::string(runtime::relation_name(k)));
  return out;
}

py::dict rule_dict(const runtime::pair_rule& r) {
  py::dict d;
  d["a"] = r.a;
  d["b"] = r.b;
  d["relations"] = r.relations;
  d["relation_names"] = relation_names(r.relations);
  d["confidence"] = r.confidence;
  return d;
}

std::int64_t duration_samples(const tables& t, std::optional<double> seconds,
                              std::optional<std::int64_t> samples) {
  if (seconds.has_value() == samples.has_value())
    throw py::value_error("give the duration either in seconds or in samples (exactly one)");
  std::int64_t n = 0;
  if (samples) {
    n = *samples;
  } else {
    if (!std::isfinite(*seconds) || *seconds <= 0)
      throw py::value_error(fmt::format("seconds must be a positive finite time, not {}", *seconds));
    n = static_cast<std::int64_t>(std::llround(*seconds / t.dt));
  }
  if (n < 1 || n > runtime::max_sample_duration)
    throw py::value_error(fmt::format("a sample lasts 1 to {} samples, not {}",
                                      runtime::max_sample_duration, n));
  return n;
}

runtime::sample_result draw(const tables& t, std::uint64_t seed, std::int64_t samples,
                            std::uint64_t search_budget) {
  runtime::sample_options opts;
  opts.seed = seed;
  opts.duration = samples;
  opts.search_budget = search_budget;
  runtime::sample_result r;
  {
    py::gil_scoped_release release;
    r = runtime::sample_timeline(t, opts);
  }
  if (!r.failure.empty()) {
    raise_with(exceptions().error, fmt::format("cannot sample {} samples: {}", samples, r.failure),
               {{"reason", py::str(r.failure)}});
  }
  return r;
}

runtime::intervals_file sampled_file(const tables& t, const runtime::sample_result& r) {
  auto f = runtime::to_intervals_file(t, r);
  validate_or_raise(f, "the sampled timeline");
  return f;
}

py::array_t<double> evidence_array(const runtime::evidence_table& e) {
  return to_array(e.values, static_cast<py::ssize_t>(e.samples()),
                  static_cast<py::ssize_t>(e.label_count));
}

runtime::evidence_table evidence_from(const tables& t, py::handle evidence) {
  auto a = float_array<double>(evidence, "evidence", {-1, static_cast<py::ssize_t>(t.label_count())},
                               {"T"});
  runtime::evidence_table e;
  e.label_count = t.label_count();
  e.values.assign(a.data(), a.data() + a.size());
  return e;
}

}  // namespace

void bind_tables(py::module_& m) {
  py::class_<tables, shared_tables>(m, "Tables",
                                    "The runtime tables of a compiled task (docs/tables.md).")
      .def_static(
          "load",
          [](py::handle path) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            runtime::result<tables> r;
            {
              py::gil_scoped_release release;
              r = runtime::load_tables_file(p);
            }
            return from_result(std::move(r), p);
          },
          py::arg("path"), "Loads tables from a file, JSON or binary (told apart by the magic).")
      .def_static(
          "from_json",
          [](const std::string& text) { return from_result(runtime::load_tables(text), "<json>"); },
          py::arg("text"), "Parses tables from their JSON text.")
      .def_static(
          "from_bytes",
          [](py::bytes data) {
            const std::string bytes = data;
            return from_result(runtime::is_tables_binary(bytes) ? runtime::load_tables_binary(bytes)
                                                                : runtime::load_tables(bytes),
                               "<bytes>");
          },
          py::arg("data"), "Decodes tables from bytes: the binary encoding or JSON text.")
      .def(
          "to_json", [](const tables& t) { return runtime::write_tables(t); },
          "The deterministic JSON text (what `maherp compile` writes).")
      .def(
          "to_bytes", [](const tables& t) { return py::bytes(runtime::write_tables_binary(t)); },
          "The binary encoding (what `maherp compile --format binary` writes).")
      .def(
          "save",
          [](const tables& t, py::handle path, const std::string& format) {
            const auto f = runtime::parse_tables_encoding(format);
            if (!f)
              throw py::value_error(fmt::format("format '{}': it must be {}", format,
                                                runtime::tables_encoding_choices));
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            const std::string bytes = runtime::encode_tables(t, *f);
            if (auto err = runtime::write_file_atomically(p, bytes)) raise_io_error(*err);
          },
          py::arg("path"), py::arg("format") = "json", "Writes the tables atomically.")
      .def(
          "__eq__", [](const tables& a, const tables& b) { return a == b; }, py::is_operator())
      .def_property_readonly("task", [](const tables& t) { return t.task; })
      .def_property_readonly(
          "dt", [](const tables& t) { return t.dt; }, "Seconds per sample.")
      .def_property_readonly("source_file", [](const tables& t) { return t.source_file; })
      .def_property_readonly("source_hash", [](const tables& t) { return t.source_hash; })
      .def_property_readonly(
          "labels",
          [](const tables& t) {
            std::vector<std::string> names;
            for (const auto& l : t.labels) names.push_back(l.name);
            return names;
          },
          "Every label's name, in table index order (level-0 labels and composites).")
      .def_property_readonly("label_levels",
                             [](const tables& t) {
                               std::vector<std::int32_t> v;
                               for (const auto& l : t.labels) v.push_back(l.level);
                               return to_array(v);
                             })
      .def_property_readonly(
          "label_streams",
          [](const tables& t) {
            std::vector<std::int32_t> v;
            for (const auto& l : t.labels) v.push_back(l.stream);
            return to_array(v);
          },
          "Each label's stream index; -1 for a composite.")
      .def_property_readonly("channels",
                             [](const tables& t) {
                               py::list out;
                               for (const auto& c : t.channels)
                                 out.append(py::make_tuple(c.name, c.unit));
                               return out;
                             })
      .def_property_readonly(
          "streams",
          [](const tables& t) {
            py::list out;
            for (const auto& s : t.streams) {
              py::dict d;
              d["name"] = s.name;
              d["labels"] = s.labels;
              d["initial"] = to_array(s.initial);
              d["transitions"] = to_array(s.transitions, static_cast<py::ssize_t>(s.labels.size()),
                                          static_cast<py::ssize_t>(s.columns()));
              out.append(d);
            }
            return out;
          },
          "Per stream: name, labels, initial distribution and transitions [n, n + 1] (last column: "
          "end).")
      .def_property_readonly("levels",
                             [](const tables& t) {
                               py::list out;
                               for (const auto& l : t.levels) {
                                 py::dict d;
                                 d["index"] = l.index;
                                 d["name"] = l.name;
                                 d["labels"] = l.labels;
                                 py::list rules;
                                 for (const auto& r : l.composition) rules.append(rule_dict(r));
                                 d["composition"] = rules;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly(
          "durations",
          [](const tables& t) {
            py::list out;
            for (const auto& l : t.labels) out.append(duration_dict(l.duration));
            return out;
          },
          "Per label: min, max and the pmf, survival and hazard over [min, max] as arrays.")
      .def(
          "duration",
          [](const tables& t, py::handle label) {
            int i = -1;
            if (py::isinstance<py::str>(label)) {
              auto k = t.find_label(label.cast<std::string>());
              if (!k) throw py::key_error(fmt::format("no label '{}'", label.cast<std::string>()));
              i = *k;
            } else {
              i = label.cast<int>();
              if (i < 0 || i >= static_cast<int>(t.label_count()))
                throw py::index_error(
                    fmt::format("label index {} out of range 0..{}", i, t.label_count() - 1));
            }
            return duration_dict(t.labels[static_cast<std::size_t>(i)].duration);
          },
          py::arg("label"), "The duration distribution of one label (name or index).")
      .def_property_readonly(
          "admissible",
          [](const tables& t) {
            return to_array(t.admissible.masks, static_cast<py::ssize_t>(t.label_count()),
                            static_cast<py::ssize_t>(t.label_count()));
          },
          "The hard admissible masks A[i, j] (13-bit Allen relation sets, uint16) [L, L].")
      .def_property_readonly("soft_rules",
                             [](const tables& t) {
                               py::list out;
                               for (const auto& r : t.admissible.soft) out.append(rule_dict(r));
                               return out;
                             })
      .def("plausibility", &tables::plausibility, py::arg("a"), py::arg("b"), py::arg("relation"),
           "psi(a, b, k): 1 or 0 for a hard rule, c or 1 - c for a soft one.")
      .def_property_readonly(
          "composites",
          [](const tables& t) {
            py::list out;
            for (const auto& c : t.composites) {
              py::dict d;
              d["name"] = c.name;
              d["level"] = c.level;
              d["label"] = c.label;
              py::list slots;
              for (const auto& s : c.slots) slots.append(py::make_tuple(s.name, s.labels));
              d["slots"] = slots;
              d["relations"] = to_array(c.relations, static_cast<py::ssize_t>(c.slot_count()),
                                        static_cast<py::ssize_t>(c.slot_count()));
              d["closed"] = c.closed;
              d["duration_min"] = c.duration_min;
              d["duration_max"] = c.duration_max;
              d["duration_source"] = c.duration_source == runtime::hull_source::network  ? "network"
                                     : c.duration_source == runtime::hull_source::within ? "within"
                                                                                         : "slots";
              out.append(d);
            }
            return out;
          })
      .def(
          "find_label",
          [](const tables& t, const std::string& name) -> py::object {
            auto k = t.find_label(name);
            return k ? py::cast(*k) : py::none();
          },
          py::arg("name"))
      .def(
          "sample",
          [](const tables& t, std::uint64_t seed, std::optional<double> seconds,
             std::optional<std::int64_t> samples, std::uint64_t search_budget) {
            return sampled_file(t, draw(t, seed, duration_samples(t, seconds, samples), search_budget));
          },
          py::arg("seed"), py::arg("seconds") = py::none(), py::kw_only(),
          py::arg("samples") = py::none(), py::arg("search_budget") = 20000,
          "Draws one timeline (what `maherp sample` writes): Intervals with track 'sampled'.")
      .def(
          "sample_with_evidence",
          [](const tables& t, std::uint64_t seed, std::optional<double> seconds,
             std::optional<std::int64_t> samples, double margin, double sd) {
            if (!(std::isfinite(margin) && margin >= 0 && std::isfinite(sd) && sd >= 0))
              throw py::value_error("margin and sd must be finite and >= 0");
            const std::int64_t n = duration_samples(t, seconds, samples);
            auto r = draw(t, seed, n, 20000);
            auto file = sampled_file(t, r);
            runtime::evidence_table e;
            {
              py::gil_scoped_release release;
              e = runtime::synthetic_evidence(t, r, n, runtime::evidence_noise{margin, sd}, seed);
            }
            return py::make_tuple(file, evidence_array(e));
          },
          py::arg("seed"), py::arg("seconds") = py::none(), py::kw_only(),
          py::arg("samples") = py::none(), py::arg("margin") = 2.0, py::arg("sd") = 1.0,
          "A timeline and synthetic evidence [T, L] drawn from it (what `maherp sample --evidence "
          "--evidence-noise margin=M,sd=S` writes; composite columns are 0).")
      .def(
          "read_evidence",
          [](const tables& t, py::handle path) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            runtime::result<runtime::evidence_table> r;
            {
              py::gil_scoped_release release;
              r = runtime::read_evidence_file(p, t);
            }
            if (!r) raise_problems(p, r);
            return evidence_array(*r);
          },
          py::arg("path"), "Reads an evidence file (maherp.evidence CSV) as an array [T, L].")
      .def(
          "write_evidence",
          [](const tables& t, py::handle path, py::handle evidence) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            auto e = evidence_from(t, evidence);
            if (auto err = runtime::write_file_atomically(p, runtime::write_evidence(t, e)))
              raise_io_error(*err);
          },
          py::arg("path"), py::arg("evidence"),
          "Writes evidence [T, L] as a maherp.evidence CSV file.")
      .def("__repr__", [](const tables& t) {
        return fmt::format("<Tables '{}': {} labels, {} composites, {} streams, dt={}>", t.task,
                           t.label_count() - t.composites.size(), t.composites.size(),
                           t.streams.size(), t.dt);
      });
}

}  // namespace maherp::python
