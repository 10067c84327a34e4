// maherp train: data (train split only, a validation part held out), normalisation, metadata,
// the baselines' closed forms, residual covariances, progress and the atomic write.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "maherp/runtime/predictor_scoring.hpp"
#include "maherp/runtime/predictors.hpp"
#include "maherp/training/training.hpp"
#include "torch_backend.hpp"

namespace maherp::training {

namespace {

using runtime::model_file;

struct split_label {
  std::string name;
  std::vector<std::size_t> train, validation;  // trajectory indices (never a test one)
};

std::string fmt_duration(double s) {
  char b[32];
  if (s >= 3600) std::snprintf(b, sizeof b, "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  else if (s >= 60) std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  else std::snprintf(b, sizeof b, "%.0fs", s);
  return b;
}

// The checksum of the arrays a model was trained on: FNV-1a over the data-set name and the
// manifest checksums of every q array of the labels used, in order.
std::optional<std::string> training_checksum(const train_options& o, const std::vector<std::string>& labels,
                                             std::string& out) {
  auto man = runtime::read_dataset_manifest(o.data);
  if (!man) return man.error();
  const runtime::dataset_definition* def = nullptr;
  for (const auto& d : man.value->datasets)
    if (d.name == o.dataset) def = &d;
  if (!def) return o.data.string() + ": the manifest has no data set '" + o.dataset + "'";
  std::uint64_t h = runtime::fnv1a64(o.dataset);
  for (const auto& l : labels)
    for (int noise : def->noise) {
      const auto* a = man.value->find(l, "q", noise);
      if (!a) return o.data.string() + ": no q array for label '" + l + "' at noise " + std::to_string(noise);
      h = runtime::fnv1a64(a->checksum, h);
    }
  out = runtime::checksum_string(h);
  return std::nullopt;
}

// Seeded split of each label's non-test trajectories into training and validation.
std::vector<split_label> split(const runtime::dataset& d, const std::vector<std::string>& labels, const train_options& o) {
  std::vector<split_label> out;
  std::mt19937_64 rng(o.seed ^ 0x5eed5eedULL);
  for (const auto& name : labels) {
    const auto* l = d.find(name);
    std::vector<std::size_t> pool;
    for (std::size_t k = 0; k < l->count; ++k)
      if (!l->test[k]) pool.push_back(k);
    if (o.max_trajectories > 0 && pool.size() > std::size_t(o.max_trajectories)) pool.resize(std::size_t(o.max_trajectories));
    std::shuffle(pool.begin(), pool.end(), rng);
    std::size_t n_val = std::size_t(std::lround(o.validation * double(pool.size())));
    if (o.validation > 0 && n_val == 0 && pool.size() > 1) n_val = 1;
    split_label s{name, {}, {}};
    s.validation.assign(pool.begin(), pool.begin() + std::ptrdiff_t(n_val));
    s.train.assign(pool.begin() + std::ptrdiff_t(n_val), pool.end());
    std::sort(s.train.begin(), s.train.end());
    std::sort(s.validation.begin(), s.validation.end());
    out.push_back(std::move(s));
  }
  return out;
}

// Per-channel mean and standard deviation of the angles and of their one-step differences,
// over the training trajectories. With the per-label loss weighting, also the scale s_{l,j} of
// each label's one-step differences that the loss divides the residual by (docs/models.md):
// s_{l,j} = min(delta_std_j, rms_{l,j}), the label's own RMS difference but never above the
// global one, so that a joint that barely moves in one label counts as much as in the others
// while a large motion keeps the weight it had.
// With an --init model, its statistics are kept instead (so that the inputs mean what they meant
// to it) and the per-label scales are clamped against its delta_std.
void normalisation(const runtime::dataset& d, const std::vector<split_label>& s, model_file& m,
                   bool forecaster, const train_options& o, const model_file* init) {
  const std::size_t T = d.samples, C = d.joints.size(), L = s.size();
  std::vector<double> sum(C), sq(C), dsq(C), label_dsq(L * C);
  std::vector<double> label_dn(L, 0.0);
  double n = 0, dn = 0;
  for (std::size_t li = 0; li < L; ++li) {
    const auto& sl = s[li];
    const auto* l = d.find(sl.name);
    for (auto k : sl.train)
      for (std::size_t t = 0; t < T; ++t)
        for (std::size_t j = 0; j < C; ++j) {
          const double x = l->angle(k, t, j, T);
          sum[j] += x;
          sq[j] += x * x;
          if (t > 0) {
            const double dx = x - l->angle(k, t - 1, j, T);
            dsq[j] += dx * dx;
            label_dsq[li * C + j] += dx * dx;
          }
        }
    n += double(sl.train.size() * T);
    dn += double(sl.train.size() * (T - 1));
    label_dn[li] = double(sl.train.size() * (T - 1));
  }
  std::vector<double> mean(C), sd(C), dsd(C);
  for (std::size_t j = 0; j < C; ++j) {
    mean[j] = sum[j] / n;
    sd[j] = std::max(std::sqrt(std::max(sq[j] / n - mean[j] * mean[j], 0.0)), 1e-6);
    dsd[j] = std::max(std::sqrt(dsq[j] / dn), 1e-9);
  }
  if (init) {
    mean = *runtime::metadata_number_list(*init, "normalisation_mean");
    sd = *runtime::metadata_number_list(*init, "normalisation_std");
    dsd = *runtime::metadata_number_list(*init, "normalisation_delta_std");
  }
  m.metadata["normalisation_mean"] = runtime::json_number_list(mean);
  m.metadata["normalisation_std"] = runtime::json_number_list(sd);
  m.metadata["normalisation_delta_std"] = runtime::json_number_list(dsd);
  if (!forecaster) return;
  m.metadata["loss_weighting"] = std::string(loss_weighting_name(o.loss_weighting));
  m.metadata["delta_scaling"] = std::string(runtime::delta_scaling_name(o.delta_scaling));
  // Floored at 1e-3 delta_std_j: a joint that never moves in a label would otherwise get an
  // unbounded weight (at most 1000 on the residual).
  std::vector<double> scale(L * C);
  for (std::size_t li = 0; li < L; ++li)
    for (std::size_t j = 0; j < C; ++j)
      scale[li * C + j] = std::clamp(std::sqrt(label_dsq[li * C + j] / label_dn[li]), 1e-3 * dsd[j], dsd[j]);
  if (o.loss_weighting != loss_weighting::global)
    m.metadata["loss_delta_scale"] = runtime::json_number_list(scale);
  if (o.delta_scaling == runtime::delta_scaling::per_label) {
    m.metadata["normalisation_label_delta_std"] = runtime::json_number_list(scale);
    if (init && init->metadata.count("normalisation_label_delta_std"))  // the inputs must mean what they meant to it
      m.metadata["normalisation_label_delta_std"] = init->metadata.at("normalisation_label_delta_std");
  }
}

// The --init model: a valid transformer_forecaster file with the architecture, sizes, W, P, target,
// difference scaling, channels and labels of this training run; nullopt or a sentence naming the file
// and what differs.
std::optional<std::string> check_init(const model_file& init, const model_file& m, const std::string& path) {
  // Keys whose absence means a default (files written before they existed) compare as that default.
  const auto value = [](const model_file& f, const char* key) {
    auto v = runtime::metadata_string(f, key);
    if (!v && std::string_view(key) == "target") return std::optional<std::string>("difference");
    if (!v && std::string_view(key) == "delta_scaling") return std::optional<std::string>("global");
    return v;
  };
  for (const char* key : {"architecture", "d_model", "heads", "layers", "ffn", "window", "horizon", "channels", "labels", "target",
                          "delta_scaling"}) {
    const auto have = value(init, key), want = value(m, key);
    if (have != want)
      return path + ": the --init model has " + key + " " + (have ? *have : std::string("(none)")) + " where this training has " +
             (want ? *want : std::string("(none)")) + " (it needs the same architecture, sizes, W, P, channels, labels, target and difference scaling)";
  }
  if (auto f = runtime::make_forecaster(init, path); !f)
    return f.error();  // every tensor's shape and value
  return std::nullopt;
}

// Windows of W + P samples every `stride` samples of the given trajectories.
detail::sequence_set sequences(const runtime::dataset& d, const std::vector<split_label>& s, bool validation,
                               const train_options& o) {
  detail::sequence_set out;
  out.length = o.window + o.horizon;
  out.channels = int(d.joints.size());
  const std::size_t T = d.samples, C = d.joints.size();
  for (std::size_t li = 0; li < s.size(); ++li) {
    const auto* l = d.find(s[li].name);
    for (auto k : validation ? s[li].validation : s[li].train)
      for (std::size_t start = 0; start + std::size_t(out.length) <= T; start += std::size_t(o.stride)) {
        for (std::size_t t = start; t < start + std::size_t(out.length); ++t)
          for (std::size_t j = 0; j < C; ++j) out.x.push_back(float(l->angle(k, t, j, T)));
        out.label.push_back(int(li));
      }
  }
  return out;
}

detail::trajectory_set trajectories(const runtime::dataset& d, const std::vector<split_label>& s, bool validation) {
  detail::trajectory_set out;
  out.samples = int(d.samples);
  out.channels = int(d.joints.size());
  for (std::size_t li = 0; li < s.size(); ++li) {
    const auto* l = d.find(s[li].name);
    for (auto k : validation ? s[li].validation : s[li].train) {
      for (std::size_t i = 0; i < d.samples * d.joints.size(); ++i) out.x.push_back(float(l->q[k * d.samples * d.joints.size() + i]));
      out.label.push_back(int(li));
    }
  }
  return out;
}

// Sigma_l: covariance of the deployed (Eigen) forecaster's one-step residuals x_W - x̂_W on the
// validation windows (the training ones when there are none), plus a small floor so that it is
// positive definite.
std::optional<std::string> set_residual_covariance(model_file& m, const detail::sequence_set& windows, const train_options& o,
                                                   std::size_t labels) {
  const std::size_t C = std::size_t(windows.channels), L = labels;
  std::vector<float> cov(L * C * C, 0.0f);
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t j = 0; j < C; ++j) cov[l * C * C + j * C + j] = 1.0f;
  m.put("residual_covariance", {std::int64_t(L), std::int64_t(C), std::int64_t(C)}, cov);
  auto f = runtime::make_forecaster(m, o.output.string());
  if (!f) return f.error();
  std::vector<double> sum(L * C * C, 0.0), mean(L * C, 0.0);
  std::vector<std::size_t> n(L, 0);
  std::vector<float> out(C);
  std::vector<std::vector<double>> residuals(L);
  for (std::size_t i = 0; i < windows.count(); ++i) {
    const float* w = windows.x.data() + i * std::size_t(windows.length) * C;
    (*f.value)->forecast(std::span<const float>(w, std::size_t(o.window) * C), windows.label[i], out);
    const std::size_t l = std::size_t(windows.label[i]);
    for (std::size_t j = 0; j < C; ++j) residuals[l].push_back(double(w[std::size_t(o.window) * C + j]) - out[j]);
    ++n[l];
  }
  for (std::size_t l = 0; l < L; ++l) {
    const auto& r = residuals[l];
    for (std::size_t k = 0; k < n[l]; ++k)
      for (std::size_t j = 0; j < C; ++j) mean[l * C + j] += r[k * C + j] / double(n[l]);
    for (std::size_t k = 0; k < n[l]; ++k)
      for (std::size_t a = 0; a < C; ++a)
        for (std::size_t b = 0; b < C; ++b)
          sum[l * C * C + a * C + b] += (r[k * C + a] - mean[l * C + a]) * (r[k * C + b] - mean[l * C + b]);
    for (std::size_t a = 0; a < C; ++a)
      for (std::size_t b = 0; b < C; ++b) {
        double v = n[l] > 1 ? sum[l * C * C + a * C + b] / double(n[l] - 1) : (a == b ? 1e-6 : 0.0);
        if (a == b) v += 1e-10;  // floor: a perfect fit would give a singular covariance
        cov[l * C * C + a * C + b] = float(v);
      }
  }
  m.put("residual_covariance", {std::int64_t(L), std::int64_t(C), std::int64_t(C)}, cov);
  return std::nullopt;
}

// The figures of the deployed Eigen forecaster on the trajectories `trajectories(li)` of each label
// (the test split, or the validation part of the training split), read only now that the model is
// fixed: runtime::forecast_along scores each trajectory; per label and channel the RMSE is pooled
// over every forecast sample of all its trajectories, and the PCC is the mean over all their
// forecasts of the per-forecast correlation (forecasts where it is undefined do not count).
template <class which>
std::optional<std::string> evaluate_forecaster(const runtime::dataset& d,
                                               const std::vector<std::string>& labels,
                                               const model_file& m, const train_options& o,
                                               which&& trajectories,
                                               std::vector<test_figures>& figures) {
  figures.clear();
  auto f = runtime::make_forecaster(m, "model");
  if (!f) return f.error();
  const std::size_t T = d.samples, C = d.joints.size();
  std::vector<double> trajectory(T * C);
  runtime::trajectory_forecasts r;
  for (std::size_t li = 0; li < labels.size(); ++li) {
    const auto* l = d.find(labels[li]);
    test_figures tf;
    tf.label = labels[li];
    // Per channel: sums of squared errors and of PCCs, and the counts they are over.
    std::vector<double> se(C, 0.0), pcc_sum(C, 0.0);
    std::vector<std::size_t> n_se(C, 0), n_pcc(C, 0);
    for (std::size_t k : trajectories(li)) {
      ++tf.trajectories;
      for (std::size_t t = 0; t < T; ++t)
        for (std::size_t j = 0; j < C; ++j) trajectory[t * C + j] = l->angle(k, t, j, T);
      if (auto e = runtime::forecast_along(**f.value, trajectory, int(li), o.stride, o.horizon, r))
        return "scoring label " + labels[li] + ", trajectory " + std::to_string(k) + ": " + *e;
      const std::size_t samples = r.starts.size() * std::size_t(r.steps);
      for (std::size_t j = 0; j < C; ++j) {
        se[j] += r.rmse[j] * r.rmse[j] * double(samples);
        n_se[j] += samples;
        pcc_sum[j] += r.pcc[j] * double(r.pcc_count[j]);
        n_pcc[j] += r.pcc_count[j];
      }
    }
    for (std::size_t j = 0; j < C; ++j) {
      tf.rmse.push_back(n_se[j] ? std::sqrt(se[j] / double(n_se[j])) : 0.0);
      tf.pcc.push_back(n_pcc[j] ? pcc_sum[j] / double(n_pcc[j]) : 0.0);
    }
    figures.push_back(std::move(tf));
  }
  return std::nullopt;
}

void evaluate_classifier(const runtime::dataset& d, const std::vector<std::string>& labels, const model_file& m,
                         const train_options& o, train_report& report) {
  auto c = runtime::make_classifier(m, "model");
  const std::size_t T = d.samples, C = d.joints.size(), n = std::size_t(o.classifier_window), L = labels.size();
  std::vector<float> x(T * C), p(L);
  const auto classes = (*c.value)->info().labels;
  for (std::size_t li = 0; li < L; ++li) {
    const auto* l = d.find(labels[li]);
    test_figures tf;
    tf.label = classes[li];
    std::size_t vote_ok = 0, prefix_ok = 0;
    for (std::size_t k = 0; k < l->count; ++k) {
      if (!l->test[k]) continue;
      ++tf.trajectories;
      for (std::size_t i = 0; i < T * C; ++i) x[i] = float(l->q[k * T * C + i]);
      std::vector<std::size_t> votes(L, 0);
      for (std::size_t s = 0; s + n <= T; ++s) {
        (*c.value)->classify(std::span<const float>(x.data() + s * C, n * C), p);
        ++votes[std::size_t(std::max_element(p.begin(), p.end()) - p.begin())];
      }
      vote_ok += std::size_t(std::max_element(votes.begin(), votes.end()) - votes.begin()) == li;
      (*c.value)->classify(x, p);
      prefix_ok += std::size_t(std::max_element(p.begin(), p.end()) - p.begin()) == li;
    }
    tf.vote_accuracy = tf.trajectories ? double(vote_ok) / double(tf.trajectories) : 0.0;
    tf.prefix_accuracy = tf.trajectories ? double(prefix_ok) / double(tf.trajectories) : 0.0;
    report.test.push_back(std::move(tf));
  }
}

// A progress line: on a terminal rewritten in place, otherwise one line per epoch.
struct progress_bar {
  std::ostream& os;
  bool enabled, in_place;
  int epochs;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  void batch(int epoch, std::size_t b, std::size_t batches, double loss) {
    if (!enabled || !in_place) return;
    const double done = (double(epoch - 1) + double(b) / double(batches)) / double(epochs);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int width = 24, filled = int(done * width);
    char line[160];
    std::snprintf(line, sizeof line, "\repoch %d/%d [%s%s] %3.0f%% loss %.5g ETA %s   ", epoch, epochs,
                  std::string(std::size_t(filled), '#').c_str(), std::string(std::size_t(width - filled), '.').c_str(),
                  100 * done, loss, done > 0 ? fmt_duration(elapsed * (1 - done) / done).c_str() : "?");
    os << line << std::flush;
  }
  void epoch(const epoch_record& r) {
    if (!enabled) return;
    char line[160];
    std::snprintf(line, sizeof line, "%sepoch %d/%d: train loss %.5g, validation loss %.5g, %.1f s%s\n", in_place ? "\r" : "",
                  r.epoch, epochs, r.train_loss, r.validation_loss, r.seconds, in_place ? std::string(30, ' ').c_str() : "");
    os << line << std::flush;
  }
};

}  // namespace

std::optional<std::string> train(const train_options& o, train_report& report, std::ostream& progress,
                                 const volatile bool* interrupted) {
  const bool is_forecaster = o.kind == predictor_kind::forecaster;
  const bool is_classifier = o.kind == predictor_kind::classifier;
  const bool is_baseline = o.kind == predictor_kind::baseline;
  auto d = runtime::load_dataset(o.data, o.dataset);
  if (!d) return d.error();
  std::vector<std::string> labels = o.labels;
  if (labels.empty())
    for (const auto& l : d.value->labels) labels.push_back(l.name);
  for (const auto& l : labels)
    if (!d.value->find(l)) return o.data.string() + ": data set " + o.dataset + " has no label '" + l + "'";
  if (!o.classes.empty() && o.classes.size() != labels.size())
    return "--classes names " + std::to_string(o.classes.size()) + " classes for " + std::to_string(labels.size()) + " labels";
  const int T = int(d.value->samples);
  if (!is_classifier && o.window + o.horizon > T)
    return "W + P = " + std::to_string(o.window + o.horizon) + " is longer than the trajectories (" + std::to_string(T) + " samples)";
  if (is_classifier && o.classifier_window > T) return "the classifier window is longer than the trajectories";
  if (o.stride < 1 || o.epochs < 0 || o.batch < 1 || o.window < 1 || o.horizon < 1)
    return "stride, batch, W and P must be positive, epochs not negative";

  model_file m;
  if (auto e = training_checksum(o, labels, report.training_data)) return e;
  m.metadata["training_data"] = report.training_data;
  m.metadata["dataset"] = o.dataset;
  m.metadata["command"] = o.command;
  m.metadata["seed"] = std::to_string(o.seed);
  m.metadata["generator"] = "maherp train 0.1.0";
  m.metadata["channels"] = runtime::json_string_list(d.value->joints);
  auto s = split(*d.value, labels, o);
  for (const auto& sl : s)
    if (sl.train.empty()) return o.data.string() + ": label '" + sl.name + "' has no training trajectories";
  if (o.delta_scaling == runtime::delta_scaling::per_label &&
      o.loss_weighting != loss_weighting::global)
    return "--delta-scaling per-label already measures each label's residuals in its own scale; "
           "it needs --loss-weighting global";
  std::optional<model_file> init;
  if (!o.init.empty()) {
    if (!is_forecaster) return o.init.string() + ": --init is for forecasters only";
    auto r = runtime::read_model_file(o.init);
    if (!r) return r.error();
    init = std::move(*r.value);
    // Checked here because the normalisation is taken from it before the rest is compared.
    for (const char* key : {"normalisation_mean", "normalisation_std", "normalisation_delta_std"})
      if (auto v = runtime::metadata_number_list(*init, key); !v || v->size() != d.value->joints.size())
        return o.init.string() + ": the --init model has no " + key + " of " + std::to_string(d.value->joints.size()) +
               " numbers (one per channel of the data set)";
  } else if (o.epochs == 0 && !is_baseline) {
    return "--epochs 0 needs --init MODEL (a random model would be written untrained)";
  }
  normalisation(*d.value, s, m, is_forecaster, o, init ? &*init : nullptr);

  if (is_classifier) {
    std::vector<std::string> classes = o.classes.empty() ? labels : o.classes;
    m.metadata["architecture"] = std::string(runtime::transformer_classifier_name);
    m.metadata["labels"] = runtime::json_string_list(classes);
    m.metadata["data_labels"] = runtime::json_string_list(labels);
    m.metadata["window"] = std::to_string(o.classifier_window);
    m.metadata["max_length"] = std::to_string(T);
  } else {
    m.metadata["architecture"] =
        std::string(is_baseline ? baseline_name(o.baseline) : runtime::transformer_forecaster_name);
    m.metadata["labels"] = runtime::json_string_list(labels);
    m.metadata["window"] = std::to_string(o.window);
    m.metadata["horizon"] = std::to_string(o.horizon);
    if (is_forecaster) m.metadata["target"] = std::string(runtime::forecast_target_name(o.target));
  }
  if (!is_baseline) {
    m.metadata["d_model"] = std::to_string(o.size.d_model);
    m.metadata["heads"] = std::to_string(o.size.heads);
    m.metadata["layers"] = std::to_string(o.size.layers);
    m.metadata["ffn"] = std::to_string(o.size.ffn);
    m.metadata["epochs"] = std::to_string(o.epochs);
    m.metadata["batch"] = std::to_string(o.batch);
    std::ostringstream lr;
    lr.precision(17);
    lr << o.learning_rate;
    m.metadata["learning_rate"] = lr.str();
    m.metadata["lr_schedule"] = std::string(lr_schedule_name(o.lr_schedule));
    m.metadata["stride"] = std::to_string(o.stride);
    if (o.size.d_model % o.size.heads != 0) return "--heads must divide --d-model";
  }
  if (is_baseline && o.baseline == baseline::dct_ridge) {
    if (o.basis < 1 || o.basis > o.window) return "--basis must be in [1, W]";
    m.metadata["basis"] = std::to_string(o.basis);
    std::ostringstream ridge;
    ridge.precision(17);
    ridge << o.ridge;
    m.metadata["ridge"] = ridge.str();
  }
  if (auto e = runtime::expected_tensors(m, o.output.string()); !e) return e.error();
  if (init) {
    if (auto e = check_init(*init, m, o.init.string())) return e;
    // The file's bytes identify the starting point; its command says how it was trained.
    std::ifstream in(o.init, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    m.metadata["init_model"] = o.init.filename().string();
    m.metadata["init_model_hash"] = runtime::checksum_string(runtime::fnv1a64(bytes.str()));
    if (auto c = runtime::metadata_string(*init, "command")) m.metadata["init_command"] = *c;
  }

  progress_bar bar{progress, o.progress, o.progress_in_place, o.epochs};
  detail::progress_hooks hooks{[&](int e, std::size_t b, std::size_t n, double l) { bar.batch(e, b, n, l); },
                               [&](const epoch_record& r) { bar.epoch(r); }};
  if (is_classifier) {
    auto tr = trajectories(*d.value, s, false), va = trajectories(*d.value, s, true);
    report.train_windows = tr.count();
    report.validation_windows = va.count();
    std::vector<float> prior(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) prior[i] = float(double(s[i].train.size()) / double(tr.count()));
    m.put("prior", {std::int64_t(prior.size())}, prior);
    if (auto e = detail::fit_classifier(m, tr, va.count() ? va : tr, o, report, hooks, interrupted)) return *e == "interrupted" ? "interrupted: nothing written" : *e;
  } else {
    auto tr = sequences(*d.value, s, false, o), va = sequences(*d.value, s, true, o);
    report.train_windows = tr.count();
    report.validation_windows = va.count();
    if (tr.count() == 0) return "no training windows (trajectories shorter than W + P?)";
    if (is_baseline) {
      if (o.baseline == baseline::dct_ridge) {
        const std::size_t C = std::size_t(tr.channels), row = std::size_t(tr.length) * C;
        runtime::dct_ridge_fit fit(int(s.size()), int(C), o.window, o.horizon, o.basis);
        std::vector<double> h(std::size_t(o.window) * C), f(std::size_t(o.horizon) * C);
        for (std::size_t i = 0; i < tr.count(); ++i) {
          if (interrupted && *interrupted) return "interrupted: nothing written";
          const float* w = tr.x.data() + i * row;
          std::copy_n(w, h.size(), h.begin());
          std::copy_n(w + h.size(), f.size(), f.begin());
          fit.add(tr.label[i], h, f);
        }
        m.put("weights", {std::int64_t(s.size()), std::int64_t(o.basis * int(C) + 1), std::int64_t(o.horizon * int(C))},
              fit.solve(o.ridge));
      }
    } else {
      if (auto e = detail::fit_forecaster(m, tr, va.count() ? va : tr, o, report, hooks, interrupted, init ? &*init : nullptr))
        return *e == "interrupted" ? "interrupted: nothing written" : *e;
    }
    if (auto e = set_residual_covariance(m, va.count() ? va : tr, o, s.size())) return e;
  }
  if (!report.epochs.empty() || init) {
    m.metadata["best_epoch"] = std::to_string(report.best_epoch);
    std::ostringstream vl;
    vl.precision(9);
    vl << (report.best_epoch > 0 ? report.epochs[std::size_t(report.best_epoch - 1)].validation_loss
                                 : report.initial_validation_loss);
    m.metadata["validation_loss"] = vl.str();
  }
  // The file must load as what it claims before it is written.
  if (is_classifier) {
    if (auto c = runtime::make_classifier(m, o.output.string()); !c) return c.error();
  } else if (auto f = runtime::make_forecaster(m, o.output.string()); !f) {
    return f.error();
  }
  if (interrupted && *interrupted) return "interrupted: nothing written";
  if (auto e = runtime::write_model_file(o.output, m)) return e;
  if (is_classifier) {
    evaluate_classifier(*d.value, labels, m, o, report);
  } else {
    const auto validation = [&](std::size_t li) { return s[li].validation; };
    const auto test = [&](std::size_t li) {
      const auto* l = d.value->find(labels[li]);
      std::vector<std::size_t> k;
      for (std::size_t i = 0; i < l->count; ++i)
        if (l->test[i]) k.push_back(i);
      return k;
    };
    // The model is written by now: a scoring failure says so.
    if (auto e = evaluate_forecaster(*d.value, labels, m, o, validation, report.validation))
      return o.output.string() + " is written, but scoring it failed: " + *e;
    if (auto e = evaluate_forecaster(*d.value, labels, m, o, test, report.test))
      return o.output.string() + " is written, but scoring it failed: " + *e;
  }
  return std::nullopt;
}

}  // namespace maherp::training
