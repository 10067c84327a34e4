// The reaching evaluation's driver: metrics, input checks before any work, model loading, the
// order of the parts and the files they write.
#include "maherp/eval/reaching.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/hash.hpp"
#include "maherp/runtime/model_file.hpp"
#include "maherp/timeline/plot.hpp"
#include "reaching_detail.hpp"

namespace maherp::eval {

int majority_vote(std::span<const int> votes, std::span<const double> probability_sums,
                  std::size_t classes) {
  std::vector<std::size_t> count(classes, 0);
  for (int v : votes)
    if (v >= 0 && std::size_t(v) < classes) ++count[std::size_t(v)];
  int best = -1;
  for (std::size_t c = 0; c < classes; ++c) {
    if (count[c] == 0) continue;
    if (best < 0 || count[c] > count[std::size_t(best)]) {
      best = int(c);
    } else if (count[c] == count[std::size_t(best)] && c < probability_sums.size() &&
               probability_sums[c] > probability_sums[std::size_t(best)]) {
      best = int(c);
    }
  }
  return best;
}

std::optional<std::size_t> time_to_decision(std::span<const double> belief, double threshold) {
  if (belief.empty() || !(belief.back() > threshold)) return std::nullopt;
  std::size_t s = belief.size();
  while (s > 0 && belief[s - 1] > threshold) --s;
  return s;
}

const std::vector<classifier_group>& classifier_groups() {
  static const std::vector<classifier_group> groups = {
      {"I_to_ABC", 'I', {"I_to_A", "I_to_B", "I_to_C"}},
      {"A_to_BC", 'A', {"A_to_B", "A_to_C"}},
      {"B_to_AC", 'B', {"B_to_A", "B_to_C"}},
      {"C_to_AB", 'C', {"C_to_A", "C_to_B"}}};
  return groups;
}

namespace detail {

fs::path model_path(const fs::path& dir, const std::string& stem, const std::string& set) {
  return dir / fmt::format("{}-{}.safetensors", stem, set);
}

const std::string& models_of(const reaching_eval_options& o, const std::string& set) {
  return o.model_set.empty() ? set : o.model_set;
}

const std::vector<forecaster_kind>& forecaster_kinds() {
  static const std::vector<forecaster_kind> k = {{"forecaster", "transformer"},
                                                  {"ridge", "dct_ridge"},
                                                  {"constant-velocity", "constant_velocity"}};
  return k;
}

std::string dynamics_stem(dynamics_model d) {
  if (d == dynamics_model::none) return {};
  if (d == dynamics_model::transformer) return "forecaster";
  return std::string(dynamics_model_name(d));
}

std::vector<forecaster_kind> needed_forecasters(const reaching_eval_options& o) {
  std::vector<forecaster_kind> out;
  for (const auto& k : forecaster_kinds()) {
    bool need = o.forecast && (o.forecasters.empty() ||
                               std::find(o.forecasters.begin(), o.forecasters.end(), k.report) !=
                                   o.forecasters.end());
    if (o.end_to_end) need = need || k.stem == "forecaster" || k.stem == dynamics_stem(o.dynamics);
    if (need) out.push_back(k);
  }
  return out;
}

double cpu_seconds(bool timing) {
  if (!timing) return 0;
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::vector<std::string> datasets_of(const reaching_eval_options& o,
                                     const runtime::dataset_manifest& m) {
  if (!o.datasets.empty()) return o.datasets;
  std::vector<std::string> out;
  for (const char* name : {"D-0", "D-0-10-30"})
    for (const auto& d : m.datasets)
      if (d.name == name) out.push_back(name);
  return out;
}

void write_output(const reaching_eval_options& o, const std::string& name, const std::string& bytes) {
  if (auto e = runtime::write_file_atomically(o.output / name, bytes)) throw std::runtime_error(*e);
}

void progress(const reaching_eval_options& o, const std::string& what, std::size_t done,
              std::size_t total) {
  if (o.progress) o.progress(what, done, total);
}

namespace {

// The checksum `maherp train` records: FNV-1a over the data-set name and the manifest checksums
// of every q array of the labels used, in order (docs/models.md, `training_data`).
std::optional<std::string> check_trained_on(const runtime::model_file& m, const fs::path& file,
                                            const runtime::dataset_manifest& man,
                                            const std::string& set, const fs::path& data) {
  auto recorded = runtime::metadata_string(m, "training_data");
  if (!recorded)
    return fmt::format("{}: the model records no training_data checksum, so it cannot be checked "
                       "against data set {}",
                       file.string(), set);
  auto labels = runtime::metadata_string_list(m, "data_labels");
  if (!labels) labels = runtime::metadata_string_list(m, "labels");
  if (!labels) return fmt::format("{}: metadata 'labels' is missing", file.string());
  const runtime::dataset_definition* def = nullptr;
  for (const auto& d : man.datasets)
    if (d.name == set) def = &d;
  if (!def) return fmt::format("the data has no data set '{}'", set);
  std::uint64_t h = runtime::fnv1a64(set);
  for (const auto& l : *labels)
    for (int noise : def->noise) {
      const auto* a = man.find(l, "q", noise);
      if (!a)
        return fmt::format("{}: it was trained on label '{}', which data set {} does not have",
                           file.string(), l, set);
      h = runtime::fnv1a64(a->checksum, h);
    }
  const std::string expected = runtime::checksum_string(h);
  if (*recorded != expected) {
    auto trained = runtime::metadata_string(m, "dataset").value_or("another data set");
    return fmt::format("{}: the model was trained on other data (training_data {}, trained on "
                       "'{}') than data set {} of {} ({}); evaluate it on the data it was "
                       "trained on",
                       file.string(), *recorded, trained, set, data.string(), expected);
  }
  return std::nullopt;
}

std::optional<std::string> check_model(const fs::path& file, runtime::model_kind kind,
                                       const runtime::dataset_manifest& man, const std::string& set,
                                       bool check_data, const fs::path& data) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return fmt::format("{}: missing: the evaluation needs this model (docs/evaluation.md)",
                       file.string());
  auto m = runtime::read_model_file(file);
  if (!m) return m.error();
  if (check_data)
    if (auto e = check_trained_on(*m.value, file, man, set, data)) return e;
  if (kind == runtime::model_kind::forecaster) {
    auto f = runtime::make_forecaster(std::move(*m.value), file.string());
    if (!f) return f.error();
  } else {
    auto c = runtime::make_classifier(std::move(*m.value), file.string());
    if (!c) return c.error();
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> load_models(const reaching_eval_options& o, const std::string& set,
                                       bool forecasters, bool classifiers, model_set& out) {
  out.dataset = set;
  if (forecasters) {
    for (const auto& k : needed_forecasters(o)) {
      auto f = runtime::load_forecaster(model_path(o.models, k.stem, set));
      if (!f) return f.error();
      out.forecasters[k.stem] = std::move(*f.value);
    }
  }
  if (classifiers) {
    for (const auto& g : classifier_groups()) {
      const fs::path file = model_path(o.models, "classifier-" + g.name, set);
      auto m = runtime::read_model_file(file);
      if (!m) return m.error();
      auto data_labels = runtime::metadata_string_list(*m.value, "data_labels");
      auto c = runtime::make_classifier(std::move(*m.value), file.string());
      if (!c) return c.error();
      std::vector<int> classes;
      for (std::size_t i = 0; i < g.labels.size(); ++i) {
        int k = -1;
        if (data_labels) {
          auto it = std::find(data_labels->begin(), data_labels->end(), g.labels[i]);
          if (it != data_labels->end()) k = int(it - data_labels->begin());
        } else {
          k = (*c.value)->info().label_index(g.labels[i]);
        }
        if (k < 0 || std::size_t(k) >= (*c.value)->info().labels.size())
          return fmt::format("{}: the classifier does not separate label '{}'", file.string(),
                             g.labels[i]);
        classes.push_back(k);
      }
      if ((*c.value)->info().labels.size() != g.labels.size())
        return fmt::format("{}: the classifier has {} classes; {} needs {}", file.string(),
                           (*c.value)->info().labels.size(), g.name, g.labels.size());
      out.classifiers.push_back(std::move(*c.value));
      out.classes.push_back(std::move(classes));
    }
  }
  return std::nullopt;
}

}  // namespace detail

using namespace detail;

std::optional<std::string> check_reaching_inputs(const reaching_eval_options& o) {
  auto man = runtime::read_dataset_manifest(o.data);
  if (!man) return man.error();
  const auto sets = datasets_of(o, *man.value);
  if (sets.empty())
    return fmt::format("{}: the data has neither D-0 nor D-0-10-30; name one with --dataset",
                       o.data.string());
  std::size_t test = 0;
  for (const auto& t : man.value->test) test += t.size();
  if (test == 0) return fmt::format("{}: the data has no test split", o.data.string());
  for (const auto& g : classifier_groups())
    for (const auto& l : g.labels)
      if (std::find(man.value->labels.begin(), man.value->labels.end(), l) ==
          man.value->labels.end())
        return fmt::format("{}: the data has no label '{}' (the evaluation needs all nine)",
                           o.data.string(), l);
  for (const auto& set : sets) {
    bool found = false;
    for (const auto& d : man.value->datasets) found = found || d.name == set;
    if (!found) return fmt::format("{}: the data has no data set '{}'", o.data.string(), set);
    for (const auto& f : o.forecasters)
      if (f != "transformer" && f != "dct_ridge" && f != "constant_velocity")
        return fmt::format("forecaster '{}': use transformer, dct_ridge or constant_velocity", f);
    const std::string& mset = models_of(o, set);
    if (mset != set && o.check_training_data) {
      bool has = false;
      for (const auto& d : man.value->datasets) has = has || d.name == mset;
      if (!has)
        return fmt::format("{}: the data has no data set '{}' to check the models' training data "
                           "against; add --other-data to evaluate them anyway",
                           o.data.string(), mset);
    }
    if (o.forecast || o.end_to_end)
      for (const auto& k : needed_forecasters(o))
        if (auto e = check_model(model_path(o.models, k.stem, mset), runtime::model_kind::forecaster,
                                 *man.value, mset, o.check_training_data, o.data))
          return e;
    if (o.classify || o.end_to_end)
      for (const auto& g : classifier_groups())
        if (auto e = check_model(model_path(o.models, "classifier-" + g.name, mset),
                                 runtime::model_kind::classifier, *man.value, mset,
                                 o.check_training_data, o.data))
          return e;
  }
  if (o.window < 2 || o.horizon < 1 || o.stride < 1 || o.class_window < 1 || o.class_stride < 1 ||
      o.prefix_step < 1 || o.loop_stride < 1 || o.reaches < 1 || o.table_reaches < 0)
    return "window, horizon, strides and reach counts must be positive";
  if (std::size_t(o.window + o.horizon) > man.value->samples)
    return fmt::format("W + P = {} is longer than the trajectories ({} samples)",
                       o.window + o.horizon, man.value->samples);
  if (o.end_to_end) {
    if (!o.reaching_tables) return "the end-to-end evaluation needs the reaching task's tables";
    for (const auto& g : classifier_groups())
      for (const auto& l : g.labels)
        if (!o.reaching_tables->find_label(l))
          return fmt::format("the reaching tables have no label '{}'", l);
  }
  if (!o.generalisation.empty()) {
    auto g = runtime::read_dataset_manifest(o.generalisation);
    if (!g) return g.error();
    std::size_t gt = 0;
    for (const auto& t : g.value->test) gt += t.size();
    if (gt == 0) return fmt::format("{}: the data has no test split", o.generalisation.string());
    bool has_d0 = false;
    for (const auto& d : g.value->datasets) has_d0 = has_d0 || d.name == "D-0";
    if (!has_d0) return fmt::format("{}: the data has no data set D-0", o.generalisation.string());
  }
  return std::nullopt;
}

void detail::configuration_plot(const reaching_eval_options& o, const std::string& name,
                        const std::string& title, const std::vector<double>& truth,
                        const std::vector<std::pair<std::size_t, std::vector<double>>>& forecasts) {
  for (int j : {1, 2}) {
    timeline::line_plot p;
    p.title = title;
    p.x_label = "q1 [rad]";
    p.y_label = fmt::format("q{} [rad]", j + 1);
    timeline::series motion{"generated motion", {}, {}, timeline::rgb{0, 0, 0}};
    for (std::size_t t = 0; t * 3 + 2 < truth.size(); ++t) {
      motion.x.push_back(truth[t * 3]);
      motion.y.push_back(truth[t * 3 + std::size_t(j)]);
    }
    timeline::series predicted{"predicted", {}, {}, timeline::rgb{220, 30, 30}};
    for (const auto& [start, f] : forecasts) {
      (void)start;
      for (std::size_t t = 0; t * 3 + 2 < f.size(); ++t) {
        predicted.x.push_back(f[t * 3]);
        predicted.y.push_back(f[t * 3 + std::size_t(j)]);
      }
      predicted.x.push_back(NAN);
      predicted.y.push_back(NAN);
    }
    p.lines = {motion, predicted};
    auto png = timeline::render_line_plot(p);
    if (!png) throw std::runtime_error("figure " + name + ": " + png.error());
    write_output(o, fmt::format("{}-q1q{}.png", name, j + 1), *png);
  }
}

std::optional<std::string> run_reaching_eval(const reaching_eval_options& o) {
  if (auto e = check_reaching_inputs(o)) return e;
  try {
    std::error_code ec;
    fs::create_directories(o.output, ec);
    if (ec) return fmt::format("cannot create '{}': {}", o.output.string(), ec.message());
    auto man = runtime::read_dataset_manifest(o.data);
    const auto sets = datasets_of(o, *man.value);
    json report;
    report["format"] = "maherp.eval";
    report["version"] = 1;
    report["protocol"] = {{"window", o.window},
                          {"horizon", o.horizon},
                          {"stride", o.stride},
                          {"pcc_min_sd", o.pcc_min_sd},
                          {"class_window", o.class_window},
                          {"class_stride", o.class_stride},
                          {"prefix_step", o.prefix_step},
                          {"reaches", o.reaches},
                          {"table_reaches", o.table_reaches},
                          {"loop_stride", o.loop_stride},
                          {"dynamics", std::string(dynamics_model_name(o.dynamics))},
                          {"dynamics_floor", o.dynamics_floor},
                          {"dynamics_weight", o.dynamics_weight},
                          {"seed", o.seed},
                          {"timing", o.timing}};
    if (!o.model_set.empty()) report["protocol"]["model_set"] = o.model_set;
    std::map<std::string, model_set> models;
    for (const auto& set : sets) {
      model_set m;
      if (auto e = load_models(o, models_of(o, set), o.forecast || o.end_to_end,
                               o.classify || o.end_to_end, m))
        return e;
      models.emplace(set, std::move(m));
    }
    if (o.forecast || o.classify) {
      auto clean = runtime::load_dataset(o.data, "D-0");
      if (!clean) return clean.error();
      for (const auto& set : sets) {
        auto data = runtime::load_dataset(o.data, set);
        if (!data) return data.error();
        if (o.forecast)
          report["forecast"][set] = forecast_dataset(o, *data.value, *clean.value, models.at(set), "");
        if (o.classify)
          report["classify"][set] = classify_dataset(o, *data.value, models.at(set), "");
      }
      if (!o.generalisation.empty()) {
        auto g = runtime::load_dataset(o.generalisation, "D-0");
        if (!g) return g.error();
        auto& m = models.begin()->second;
        json gen;
        gen["data"] = o.generalisation.filename().string();
        gen["models"] = m.dataset;
        if (o.forecast) gen["forecast"]["D-0"] = forecast_dataset(o, *g.value, *g.value, m, "uniform-");
        if (o.classify) gen["classify"]["D-0"] = classify_dataset(o, *g.value, m, "uniform-");
        report["generalisation"] = gen;
      }
    }
    if (o.end_to_end) report["end_to_end"] = end_to_end(o, models);
    write_output(o, "report.json", report.dump(2) + "\n");
    write_output(o, "report.md", markdown_report(report, o));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return std::nullopt;
}

}  // namespace maherp::eval
