// Python bindings of the predictors (forecasters and classifiers from model files) and of the
// reaching data sets, whose arrays are handed to NumPy without a copy.
#include <fmt/format.h>

#include <atomic>
#include <filesystem>

#include "common.hpp"
#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/predictors.hpp"

namespace maherp::python {
namespace {

std::string fspath(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

template <class T>
std::unique_ptr<T> loaded_or_raise(runtime::result<std::unique_ptr<T>> r, const std::string& path) {
  if (r) return std::move(*r.value);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    PyErr_SetString(PyExc_FileNotFoundError, fmt::format("{}: no such file", path).c_str());
    throw py::error_already_set();
  }
  raise_with(exceptions().format_error, r.error(),
             {{"source", py::str(path)},
              {"location", py::str("")},
              {"reason", py::str(r.error())},
              {"problems", py::list()}});
}

// A predictor and its output buffer; `busy` keeps a second thread out while the GIL is released.
template <class P>
struct py_predictor {
  std::unique_ptr<P> p;
  std::atomic<bool> busy{false};
};

struct busy_guard {
  std::atomic<bool>& flag;
  explicit busy_guard(std::atomic<bool>& b) : flag(b) {
    if (flag.exchange(true)) throw std::runtime_error("the predictor is in use by another thread");
  }
  ~busy_guard() { flag = false; }
  busy_guard(const busy_guard&) = delete;
  busy_guard& operator=(const busy_guard&) = delete;
};

template <class Class, class P>
void bind_info(Class& c) {
  c.def_property_readonly("architecture", [](const P& w) { return w.p->info().architecture; })
      .def_property_readonly("labels", [](const P& w) { return w.p->info().labels; })
      .def_property_readonly("channels", [](const P& w) { return w.p->info().channels; })
      .def_property_readonly("window", [](const P& w) { return w.p->info().window; })
      .def_property_readonly("horizon", [](const P& w) { return w.p->info().horizon; })
      .def_property_readonly("max_length", [](const P& w) { return w.p->info().max_length; });
}

int label_of(const runtime::predictor_info& info, py::handle label) {
  if (py::isinstance<py::str>(label)) {
    const int i = info.label_index(label.cast<std::string>());
    if (i < 0)
      throw py::key_error(fmt::format("the model has no label '{}'", label.cast<std::string>()));
    return i;
  }
  const int i = label.cast<int>();
  if (i < 0 || i >= static_cast<int>(info.labels.size()))
    throw py::index_error(fmt::format("label index {} out of range 0..{}", i,
                                      static_cast<int>(info.labels.size()) - 1));
  return i;
}

// Hands a vector to NumPy without copying: the array's base owns the data set.
template <class T>
py::array view(const std::shared_ptr<runtime::dataset>& owner, const std::vector<T>& v,
               std::vector<py::ssize_t> shape) {
  auto* keep = new std::shared_ptr<runtime::dataset>(owner);
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<runtime::dataset>*>(p); });
  return py::array_t<T>(shape, v.data(), base);
}

}  // namespace

void bind_models(py::module_& m) {
  using forecaster = py_predictor<runtime::forecaster>;
  using classifier = py_predictor<runtime::classifier>;

  py::class_<forecaster> fc(m, "Forecaster", "A motion forecaster loaded from a model file (docs/models.md).");
  fc.def(py::init([](py::handle path) {
        const std::string p = fspath(path);
        auto w = std::make_unique<forecaster>();
        w->p = loaded_or_raise(runtime::load_forecaster(p), p);
        return w;
      }),
      py::arg("path"));
  bind_info<decltype(fc), forecaster>(fc);
  fc.def(
        "forecast",
        [](forecaster& w, py::handle window, py::handle label, std::optional<int> steps) {
          const auto& info = w.p->info();
          const auto C = static_cast<py::ssize_t>(info.channels.size());
          auto h = float_array<float>(window, "window", {info.window, C}, {});
          const int l = label_of(info, label);
          const int k = steps.value_or(info.horizon);
          if (k < 1 || k > info.horizon)
            throw py::value_error(fmt::format("steps must be 1..{}, not {}", info.horizon, k));
          py::array_t<float> out({static_cast<py::ssize_t>(k), C});
          std::optional<std::string> err;
          {
            busy_guard g(w.busy);
            float* o = out.mutable_data();
            const float* in = h.data();
            py::gil_scoped_release release;
            err = w.p->forecast(std::span<const float>(in, static_cast<std::size_t>(h.size())), l,
                                std::span<float>(o, static_cast<std::size_t>(k * C)));
          }
          if (err) throw py::value_error(*err);
          return out;
        },
        py::arg("window"), py::arg("label"), py::arg("steps") = py::none(),
        "x̂_{t+1..t+k} given the last W samples [W, C] and a label (name or index): [k, C] float32.")
      .def("residual_covariance", [](const forecaster& w, py::handle label) {
        const int l = label_of(w.p->info(), label);
        const auto C = static_cast<py::ssize_t>(w.p->info().channels.size());
        auto s = w.p->residual_covariance(l);
        py::array_t<float> out({C, C});
        std::copy(s.begin(), s.end(), out.mutable_data());
        return out;
      }, py::arg("label"));

  py::class_<classifier> cl(m, "Classifier", "A movement classifier loaded from a model file (docs/models.md).");
  cl.def(py::init([](py::handle path) {
        const std::string p = fspath(path);
        auto w = std::make_unique<classifier>();
        w->p = loaded_or_raise(runtime::load_classifier(p), p);
        return w;
      }),
      py::arg("path"));
  bind_info<decltype(cl), classifier>(cl);
  cl.def_property_readonly("classes", [](const classifier& w) { return w.p->info().labels; })
      .def_property_readonly("prior", [](const classifier& w) {
        auto s = w.p->prior();
        py::array_t<float> out(static_cast<py::ssize_t>(s.size()));
        std::copy(s.begin(), s.end(), out.mutable_data());
        return out;
      })
      .def(
          "classify",
          [](classifier& w, py::handle window) {
            const auto& info = w.p->info();
            const auto C = static_cast<py::ssize_t>(info.channels.size());
            auto x = float_array<float>(window, "window", {-1, C}, {"n"});
            if (x.shape(0) < 1 || x.shape(0) > info.max_length)
              throw py::value_error(fmt::format("window must have shape (n, {}) with 1 <= n <= {}, not ({}, {})",
                                                C, info.max_length, x.shape(0), C));
            py::array_t<float> out(static_cast<py::ssize_t>(info.labels.size()));
            std::optional<std::string> err;
            {
              busy_guard g(w.busy);
              float* o = out.mutable_data();
              const float* in = x.data();
              py::gil_scoped_release release;
              err = w.p->classify(std::span<const float>(in, static_cast<std::size_t>(x.size())),
                                  std::span<float>(o, info.labels.size()));
            }
            if (err) throw py::value_error(*err);
            return out;
          },
          py::arg("window"), "p(class | window) for a window [n, C]: float32, one per class.");

  m.def(
      "load_dataset",
      [](py::handle dir, const std::string& name) {
        const std::string d = fspath(dir);
        runtime::result<runtime::dataset> r;
        {
          py::gil_scoped_release release;
          r = runtime::load_dataset(d, name);
        }
        if (!r) {
          std::error_code ec;
          if (!std::filesystem::exists(std::filesystem::path(d) / "manifest.json", ec)) {
            PyErr_SetString(PyExc_FileNotFoundError, r.error().c_str());
            throw py::error_already_set();
          }
          raise_with(exceptions().format_error, r.error(),
                     {{"source", py::str(d)},
                      {"location", py::str("")},
                      {"reason", py::str(r.error())},
                      {"problems", py::list()}});
        }
        auto ds = std::make_shared<runtime::dataset>(std::move(*r.value));
        const auto T = static_cast<py::ssize_t>(ds->samples);
        py::dict labels;
        for (const auto& l : ds->labels) {
          const auto n = static_cast<py::ssize_t>(l.count);
          py::dict a;
          a["q"] = view(ds, l.q, {n, T, 3});
          a["wrist"] = view(ds, l.wrist, {n, T, 3});
          a["target"] = view(ds, l.target, {n, 3});
          a["noise"] = view(ds, l.noise, {n});
          a["source"] = view(ds, l.source, {n});
          py::array_t<bool> test(n);
          for (py::ssize_t i = 0; i < n; ++i) test.mutable_at(i) = l.test[static_cast<std::size_t>(i)];
          a["test"] = test;
          labels[py::str(l.name)] = a;
        }
        py::dict out;
        out["name"] = ds->name;
        out["dt"] = ds->dt;
        out["samples"] = ds->samples;
        out["joints"] = ds->joints;
        out["labels"] = labels;
        return out;
      },
      py::arg("dir"), py::arg("name"),
      "Loads one data set of a `maherp simulate` folder (sizes and checksums checked): name, dt, "
      "samples, joints and per label q and wrist [n, T, 3], target [n, 3], noise, source and test "
      "[n]. The numeric arrays are views of the loaded data (no copy).");
}

}  // namespace maherp::python
