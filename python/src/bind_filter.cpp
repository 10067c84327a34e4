// Python bindings of the recursive filter: stepping and running over NumPy evidence (the GIL
// released while it runs), beliefs as arrays, recognition, smoothing and prediction.
#include <fmt/format.h>

#include <atomic>
#include <cmath>

#include "common.hpp"
#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/recognition_file.hpp"

namespace maherp::python {
namespace {

using runtime::tables;

// A filter and the tables it points into; `busy` keeps a second thread out while the GIL is
// released (the filter's buffers are not shared-safe).
struct py_filter {
  shared_tables model;
  runtime::filter f;
  std::atomic<bool> busy{false};

  py_filter(shared_tables t, const runtime::filter_options& o) : model(std::move(t)), f(*model, o) {}
};

struct busy_guard {
  std::atomic<bool>& flag;
  explicit busy_guard(std::atomic<bool>& b) : flag(b) {
    if (flag.exchange(true))
      throw std::runtime_error("the filter is in use by another thread");
  }
  ~busy_guard() { flag = false; }
  busy_guard(const busy_guard&) = delete;
  busy_guard& operator=(const busy_guard&) = delete;
};

runtime::filter_mode parse_mode(const std::string& m) {
  if (auto mode = runtime::parse_filter_mode(m)) return *mode;
  throw py::value_error(fmt::format("mode '{}': use {}", m, runtime::filter_mode_choices));
}

int stream_index(const tables& t, py::handle s) {
  if (py::isinstance<py::str>(s)) {
    const auto name = s.cast<std::string>();
    for (std::size_t i = 0; i < t.streams.size(); ++i)
      if (t.streams[i].name == name) return static_cast<int>(i);
    throw py::key_error(fmt::format("no stream '{}'", name));
  }
  const int i = s.cast<int>();
  if (i < 0 || i >= static_cast<int>(t.streams.size()))
    throw py::index_error(fmt::format("stream index {} out of range (the tables have {} streams)", i,
                                      t.streams.size()));
  return i;
}

int level_index(const tables& t, int h) {
  if (h < 1 || h >= static_cast<int>(t.levels.size()))
    throw py::index_error(fmt::format("level {} out of range: composite levels are 1..{}", h,
                                      static_cast<int>(t.levels.size()) - 1));
  return h;
}

template <class T>
py::array_t<T> span_array(std::span<const T> s) {
  py::array_t<T> a(static_cast<py::ssize_t>(s.size()));
  std::copy(s.begin(), s.end(), a.mutable_data());
  return a;
}

runtime::intervals_file single_track(const tables& t, std::string name,
                                     const std::vector<runtime::recognised_interval>& rs) {
  runtime::intervals_file f;
  f.task = t.task;
  f.dt = t.dt;
  std::vector<std::string> names;
  for (const auto& l : t.labels) names.push_back(l.name);
  f.labels = names;
  runtime::track tr{std::move(name), {}};
  for (const auto& r : rs)
    if (r.end > r.start) tr.intervals.push_back(runtime::to_interval(t, r));
  f.tracks.push_back(std::move(tr));
  return f;
}

py::dict run(py_filter& pf, py::handle evidence) {
  const tables& t = *pf.model;
  const auto L = static_cast<py::ssize_t>(t.label_count());
  auto e = float_array<double>(evidence, "evidence", {-1, L}, {"T"});
  const py::ssize_t T = e.shape(0);
  busy_guard guard(pf.busy);

  const std::size_t S = t.streams.size();
  std::vector<py::array_t<double>> streams;
  std::vector<double*> stream_out;
  for (std::size_t s = 0; s < S; ++s) {
    streams.emplace_back(std::vector<py::ssize_t>{T, static_cast<py::ssize_t>(t.streams[s].labels.size() + 1)});
    stream_out.push_back(streams.back().mutable_data());
  }
  std::vector<int> levels;
  std::vector<py::array_t<double>> level_arrays;
  std::vector<double*> level_out;
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    if (t.levels[h].labels.empty()) continue;
    levels.push_back(static_cast<int>(h));
    level_arrays.emplace_back(std::vector<py::ssize_t>{T, static_cast<py::ssize_t>(t.levels[h].labels.size())});
    level_out.push_back(level_arrays.back().mutable_data());
  }
  py::array_t<double> log_evidence(T);
  py::array_t<bool> contradicted(T);
  double* log_out = log_evidence.mutable_data();
  bool* contradicted_out = contradicted.mutable_data();
  const double* in = e.data();
  {
    py::gil_scoped_release release;
    runtime::filter& f = pf.f;
    for (py::ssize_t k = 0; k < T; ++k) {
      const bool ok = f.step(std::span<const double>(in + k * L, static_cast<std::size_t>(L)));
      contradicted_out[k] = !ok;
      log_out[k] = f.log_evidence();
      for (std::size_t s = 0; s < S; ++s) {
        const auto post = f.label_posterior(static_cast<int>(s));
        const std::size_t n = t.streams[s].labels.size();
        double* row = stream_out[s] + static_cast<std::size_t>(k) * (n + 1);
        for (std::size_t j = 0; j < n; ++j) row[j] = j < post.size() ? post[j] : 0.0;
        row[n] = f.stream_ended_probability(static_cast<int>(s));
      }
      for (std::size_t i = 0; i < levels.size(); ++i) {
        const auto active = f.composite_active(levels[i]);
        const std::size_t n = t.levels[static_cast<std::size_t>(levels[i])].labels.size();
        double* row = level_out[i] + static_cast<std::size_t>(k) * n;
        for (std::size_t j = 0; j < n; ++j) row[j] = j < active.size() ? active[j] : 0.0;
      }
    }
  }
  py::dict out;
  py::list stream_list;
  for (auto& a : streams) stream_list.append(a);
  py::dict level_dict;
  for (std::size_t i = 0; i < levels.size(); ++i) level_dict[py::int_(levels[i])] = level_arrays[i];
  out["streams"] = stream_list;
  out["levels"] = level_dict;
  out["log_evidence"] = log_evidence;
  out["contradicted"] = contradicted;
  return out;
}

}  // namespace

void bind_filter(py::module_& m) {
  py::class_<py_filter>(m, "Filter",
                        "The recursive filter of docs/filter.md over one set of tables.")
      .def(py::init([](shared_tables t, const std::string& mode, std::size_t exact_state_limit, int lag,
                       std::uint64_t seed, std::int64_t history, int composite_samples) {
             if (!t) throw py::type_error("Filter needs Tables");
             if (lag < 0 || history < 0 || composite_samples < 0)
               throw py::value_error("lag, history and composite_samples must be >= 0");
             runtime::filter_options o;
             o.mode = parse_mode(mode);
             o.exact_state_limit = exact_state_limit;
             o.lag = lag;
             o.seed = seed;
             o.history = history;
             o.composite_samples = composite_samples;
             return std::make_unique<py_filter>(std::move(t), o);
           }),
           py::arg("tables"), py::kw_only(), py::arg("mode") = "auto",
           py::arg("exact_state_limit") = 200000, py::arg("lag") = 0, py::arg("seed") = 0,
           py::arg("history") = std::int64_t{1} << 16, py::arg("composite_samples") = 200)
      .def_property_readonly("tables", [](const py_filter& pf) { return pf.model; })
      .def_property_readonly("mode", [](const py_filter& pf) {
        return std::string(runtime::filter_mode_name(pf.f.mode()));
      }, "What runs: 'exact' or 'factorised'.")
      .def_property_readonly("notes", [](const py_filter& pf) { return pf.f.notes(); })
      .def_property_readonly("samples_seen", [](const py_filter& pf) { return pf.f.samples_seen(); })
      .def_property_readonly("log_evidence", [](const py_filter& pf) { return pf.f.log_evidence(); },
                             "log p(X_1:t).")
      .def_property_readonly("contradictions", [](const py_filter& pf) {
        return span_array(pf.f.contradictions());
      }, "Samples where the evidence contradicted the model and the filter restarted.")
      .def_property_readonly("product_state_count", [](const py_filter& pf) { return pf.f.product_state_count(); })
      .def_property_readonly("recorded", [](const py_filter& pf) { return pf.f.recorded(); })
      .def("reset", [](py_filter& pf) {
        busy_guard g(pf.busy);
        pf.f.reset();
      })
      .def(
          "step",
          [](py_filter& pf, py::handle loglik) {
            const auto L = static_cast<py::ssize_t>(pf.model->label_count());
            auto a = float_array<double>(loglik, "log_likelihoods", {L}, {});
            busy_guard g(pf.busy);
            return pf.f.step(std::span<const double>(a.data(), static_cast<std::size_t>(L)));
          },
          py::arg("log_likelihoods"),
          "Consumes one sample: natural-log likelihoods of every label [L] (composites' entries "
          "ignored). False when the evidence contradicted the model (the filter restarted).")
      .def("run", &run, py::arg("evidence"),
           "Steps through evidence [T, L] with the GIL released; returns per-sample beliefs: "
           "'streams' (list of [T, n + 1]: the stream's labels, then P(ended)), 'levels' ({h: [T, "
           "n_h]}: composite active probabilities), 'log_evidence' [T] and 'contradicted' [T].")
      .def("label_posterior", [](const py_filter& pf, py::handle s) {
        return span_array(pf.f.label_posterior(stream_index(*pf.model, s)));
      }, py::arg("stream"))
      .def("run_length_posterior", [](const py_filter& pf, py::handle s) {
        return span_array(pf.f.run_length_posterior(stream_index(*pf.model, s)));
      }, py::arg("stream"))
      .def("end_now_probability", [](const py_filter& pf, py::handle s) {
        return pf.f.end_now_probability(stream_index(*pf.model, s));
      }, py::arg("stream"))
      .def("stream_ended_probability", [](const py_filter& pf, py::handle s) {
        return pf.f.stream_ended_probability(stream_index(*pf.model, s));
      }, py::arg("stream"))
      .def("composite_active", [](const py_filter& pf, int level) {
        return span_array(pf.f.composite_active(level_index(*pf.model, level)));
      }, py::arg("level"))
      .def("composite_start", [](const py_filter& pf, int c) {
        if (c < 0 || c >= static_cast<int>(pf.model->composites.size()))
          throw py::index_error(fmt::format("composite index {} out of range", c));
        return pf.f.composite_start(c);
      }, py::arg("composite"))
      .def("map_segmentation", [](py_filter& pf, bool confidences) {
        std::vector<runtime::recognised_interval> rs;
        {
          busy_guard g(pf.busy);
          py::gil_scoped_release release;
          rs = runtime::map_segmentation(pf.f, confidences);
        }
        return single_track(*pf.model, "inferred", rs);
      }, py::arg("confidences") = true,
         "The MAP segmentation of everything stepped so far: Intervals with track 'inferred'.")
      .def("fixed_lag_labels", [](const py_filter& pf) { return runtime::fixed_lag_labels(pf.f); })
      .def("smooth", [](py_filter& pf) {
        runtime::smoothed_marginals sm;
        {
          busy_guard g(pf.busy);
          py::gil_scoped_release release;
          sm = runtime::smooth(pf.f);
        }
        py::list out;
        for (std::size_t s = 0; s < sm.streams.size(); ++s)
          out.append(to_array(sm.streams[s], static_cast<py::ssize_t>(sm.samples),
                              static_cast<py::ssize_t>(pf.model->streams[s].labels.size() + 1)));
        return out;
      }, "Smoothed marginals over what was recorded: per stream [T, n + 1] (last column: ended).")
      .def("predict", [](py_filter& pf, std::int64_t horizon) {
        if (horizon < 0) throw py::value_error("horizon must be >= 0 samples");
        runtime::prediction p;
        {
          busy_guard g(pf.busy);
          py::gil_scoped_release release;
          p = runtime::predict(pf.f, horizon);
        }
        py::list streams;
        for (const auto& s : p.streams) {
          py::dict d;
          d["remaining"] = to_array(s.remaining);
          d["next_label"] = to_array(s.next_label);
          streams.append(d);
        }
        py::dict out;
        out["streams"] = streams;
        out["intervals"] = single_track(*pf.model, "predicted", p.intervals);
        return out;
      }, py::arg("horizon"),
         "Prediction over the next `horizon` samples: per stream 'remaining' (pmf of the current "
         "segment's remaining samples) and 'next_label' (over labels + end), and 'intervals' "
         "(Intervals with track 'predicted').")
      .def("__repr__", [](const py_filter& pf) {
        return fmt::format("<Filter '{}': {} mode, {} samples seen>", pf.model->task,
                           runtime::filter_mode_name(pf.f.mode()), pf.f.samples_seen());
      });

  m.def(
      "recognise",
      [](shared_tables t, py::handle evidence, std::optional<std::int64_t> horizon, bool smooth,
         const std::string& mode, int lag, int composite_samples, std::uint64_t seed) {
        runtime::evidence_table e;
        {
          auto a = float_array<double>(evidence, "evidence", {-1, static_cast<py::ssize_t>(t->label_count())}, {"T"});
          e.label_count = t->label_count();
          e.values.assign(a.data(), a.data() + a.size());
        }
        runtime::recognition_options o;
        o.filter.mode = parse_mode(mode);
        o.filter.lag = lag;
        o.filter.composite_samples = composite_samples;
        o.filter.seed = seed;
        o.horizon = horizon.value_or(static_cast<std::int64_t>(std::llround(1.0 / t->dt)));
        o.smooth = smooth;
        runtime::recognition_result r;
        {
          py::gil_scoped_release release;
          r = runtime::run_recognition(*t, e, o);
        }
        py::dict info;
        info["mode"] = std::string(runtime::filter_mode_name(r.mode));
        info["notes"] = r.notes;
        info["contradictions"] = r.contradictions;
        info["log_evidence"] = r.log_evidence;
        return py::make_tuple(std::move(r.file), info);
      },
      py::arg("tables"), py::arg("evidence"), py::kw_only(), py::arg("horizon") = py::none(),
      py::arg("smooth") = false, py::arg("mode") = "auto", py::arg("lag") = 0,
      py::arg("composite_samples") = 200, py::arg("seed") = 0,
      "What `maherp filter` computes: (Intervals with tracks 'inferred' and 'predicted' and the "
      "belief blocks, info dict with mode, notes, contradictions and log_evidence). horizon in "
      "samples (default 1 s).");
}

}  // namespace maherp::python
