// The off-line protocols on a data set's test split: label-conditioned forecasts (PCC, RMSE,
// time per forecast) and the classifiers (sliding-window vote, incremental prefix, filter).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "maherp/eval/segmentation.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/predictor_evidence.hpp"
#include "maherp/timeline/plot.hpp"
#include "reaching_detail.hpp"

namespace maherp::eval::detail {
namespace {

std::vector<double> per_joint_mean_sd(const std::vector<std::vector<double>>& v, bool sd) {
  std::vector<double> out;
  for (const auto& j : v) {
    auto m = mean_and_sd_or_zero(j);
    out.push_back(sd ? m.sd : m.mean);
  }
  return out;
}

// The test trajectories of a label.
std::vector<std::size_t> test_trajectories(const runtime::dataset_label& l) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < l.count; ++k)
    if (l.test[k]) out.push_back(k);
  return out;
}

void copy_floats(const runtime::dataset_label& l, std::size_t traj, std::size_t first,
                 std::size_t n, std::size_t samples, std::vector<float>& out) {
  out.resize(n * 3);
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t j = 0; j < 3; ++j) out[t * 3 + j] = float(l.angle(traj, first + t, j, samples));
}

}  // namespace

json forecast_dataset(const reaching_eval_options& o, const runtime::dataset& data,
                      const runtime::dataset& clean, model_set& models, const std::string& prefix) {
  json out;
  const std::size_t T = data.samples, W = std::size_t(o.window), P = std::size_t(o.horizon);
  std::size_t total = 0, done = 0;
  for (const auto& l : data.labels) total += test_trajectories(l).size();
  total *= models.forecasters.size();
  std::vector<float> history(W * 3), forecast(P * 3);
  std::vector<double> f(P), truth(P);
  for (const auto& label : data.labels) {
    const auto* clean_label = clean.find(label.name);
    const auto tests = test_trajectories(label);
    for (const auto& kind : forecaster_kinds()) {
      if (!models.forecasters.count(kind.stem)) continue;
      if (!o.forecasters.empty() &&
          std::find(o.forecasters.begin(), o.forecasters.end(), kind.report) == o.forecasters.end())
        continue;
      auto& model = *models.forecasters.at(kind.stem);
      const int li = model.info().label_index(label.name);
      if (li < 0) continue;  // checked at load: every forecaster knows the nine labels
      // Per joint, one value per window: the report gives their mean and sd (per-window RMSEs,
      // not an RMSE pooled over the samples of all windows).
      std::vector<std::vector<double>> rmse(3), pcc(3);
      std::vector<double> times;
      std::array<std::size_t, 3> undefined{0, 0, 0};
      std::vector<std::pair<std::size_t, std::vector<double>>> figure;
      for (std::size_t traj : tests) {
        const std::size_t src = label.source[traj];
        for (std::size_t s = 0; s + W + P <= T; s += std::size_t(o.stride)) {
          copy_floats(label, traj, s, W, T, history);
          const double t0 = cpu_seconds(o.timing);
          if (auto e = model.forecast(history, li, forecast)) throw std::runtime_error(*e);
          times.push_back(cpu_seconds(o.timing) - t0);
          for (std::size_t j = 0; j < 3; ++j) {
            for (std::size_t k = 0; k < P; ++k) {
              f[k] = forecast[k * 3 + j];
              truth[k] = clean_label->angle(src, s + W + k, j, T);
            }
            rmse[j].push_back(*runtime::rmse(f, truth));  // this window's; P >= 1
            if (auto r = runtime::pearson_correlation(truth, f, o.pcc_min_sd))
              pcc[j].push_back(*r);
            else
              ++undefined[j];
          }
          // The figure: the first test trajectory of I_to_A, forecasts every 10 samples.
          if (traj == tests.front() && label.name == "I_to_A" && kind.stem == "forecaster" &&
              s % 10 == 0)
            figure.push_back({s, std::vector<double>(forecast.begin(), forecast.end())});
        }
        progress(o, fmt::format("forecast {} {} {}", data.name, label.name, kind.report), ++done,
                 total);
      }
      json row;
      row["rmse_mean"] = per_joint_mean_sd(rmse, false);
      row["rmse_std"] = per_joint_mean_sd(rmse, true);
      row["pcc_mean"] = per_joint_mean_sd(pcc, false);
      row["pcc_std"] = per_joint_mean_sd(pcc, true);
      auto tm = mean_and_sd_or_zero(times);
      row["time_mean_s"] = tm.mean;
      row["time_std_s"] = tm.sd;
      row["windows"] = times.size();
      row["pcc_undefined"] = undefined;
      out[label.name][kind.report] = row;
      if (!figure.empty() && !tests.empty()) {
        std::vector<double> tr;
        for (std::size_t t = 0; t < T; ++t)
          for (std::size_t j = 0; j < 3; ++j)
            tr.push_back(clean_label->angle(label.source[tests.front()], t, j, T));
        configuration_plot(o, fmt::format("{}forecast-{}-I_to_A", prefix, data.name),
                           fmt::format("I_to_A, forecasts of the {} Transformer (red) every 10 "
                                       "samples; black: generated motion",
                                       models.dataset),
                           tr, figure);
      }
    }
  }
  return out;
}

namespace {

// Tables of one movement of `samples` samples whose label is one of `classes` (uniform prior):
// what the filter fuses a classifier's evidence under in the `filter` protocol.
runtime::tables single_movement_tables(const std::vector<std::string>& classes, int samples,
                                       double dt) {
  runtime::tables t;
  t.task = "movement";
  t.dt = dt;
  runtime::level_table l0;
  l0.index = 0;
  l0.name = "movement";
  runtime::stream_table st;
  st.name = "arm";
  for (const auto& c : classes) {
    runtime::label_table lt;
    lt.name = c;
    lt.level = 0;
    lt.stream = 0;
    lt.duration.min = samples;
    lt.duration.max = samples;
    lt.duration.pmf = {1.0};
    runtime::derive_duration(lt.duration);
    st.labels.push_back(int(t.labels.size()));
    l0.labels.push_back(int(t.labels.size()));
    t.labels.push_back(lt);
  }
  const std::size_t n = classes.size();
  st.initial.assign(n, 1.0 / double(n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < n; ++k) st.transitions.push_back(0.0);
    st.transitions.push_back(1.0);  // the movement ends after its samples
  }
  t.streams.push_back(st);
  t.levels.push_back(l0);
  t.admissible.masks.assign(n * n, runtime::all_relations);
  return t;
}

json confusion_json(const std::vector<int>& truth, const std::vector<int>& predicted,
                    const std::vector<std::string>& classes) {
  auto m = confusion(truth, predicted, classes.size());
  std::size_t correct = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) correct += truth[i] == predicted[i];
  json j;
  j["accuracy"] = truth.empty() ? 0.0 : double(correct) / double(truth.size());
  j["macro_f1"] = macro_f1(m);
  std::vector<std::vector<std::size_t>> rows(classes.size());
  for (std::size_t r = 0; r < classes.size(); ++r)
    for (std::size_t c = 0; c < classes.size(); ++c) rows[r].push_back(m.at(r, c));
  j["confusion"] = rows;
  j["classes"] = classes;
  auto pc = per_class(m);
  json scores = json::array();
  for (std::size_t c = 0; c < classes.size(); ++c)
    scores.push_back(json{{"class", classes[c]}, {"precision", pc[c].precision},
                      {"recall", pc[c].recall}, {"f1", pc[c].f1}, {"support", pc[c].support}});
  j["per_class"] = scores;
  j["trajectories"] = truth.size();
  return j;
}

void confusion_figure(const reaching_eval_options& o, const std::string& name,
                      const std::string& title, const json& j) {
  timeline::confusion_matrix cm;
  cm.title = title;
  cm.labels = j["classes"].get<std::vector<std::string>>();
  for (const auto& row : j["confusion"])
    for (const auto& c : row) cm.counts.push_back(c.get<std::int64_t>());
  auto png = timeline::render_confusion_matrix(cm);
  if (!png) throw std::runtime_error("figure " + name + ": " + png.error());
  write_output(o, name, *png);
}

}  // namespace

json classify_dataset(const reaching_eval_options& o, const runtime::dataset& data,
                      model_set& models, const std::string& prefix) {
  json out;
  const std::size_t T = data.samples, cw = std::size_t(o.class_window);
  std::vector<std::size_t> prefixes;
  for (std::size_t n = std::size_t(o.prefix_step); n < T; n += std::size_t(o.prefix_step))
    prefixes.push_back(n);
  prefixes.push_back(T);
  timeline::line_plot curve;
  curve.title = fmt::format("{}: accuracy against prefix length", data.name);
  curve.x_label = "prefix [samples]";
  curve.y_label = "accuracy";
  curve.y_min = 0;
  curve.y_max = 1;
  const auto& groups = classifier_groups();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    auto& clf = *models.classifiers[g];
    const auto& cls = models.classes[g];
    const std::size_t C = cls.size();
    std::vector<std::string> class_names = groups[g].labels;
    auto tables = single_movement_tables(class_names, int(T), data.dt);
    std::vector<runtime::evidence_binding> bindings;
    for (std::size_t i = 0; i < C; ++i) bindings.push_back({int(i), cls[i]});
    runtime::filter_options fo;
    fo.history = 1;
    fo.composite_samples = 0;
    runtime::filter filt(tables, fo);
    std::vector<float> probs(clf.info().labels.size()), window;
    std::vector<double> row(C);
    // per protocol: truth and predicted class per trajectory, and the trajectory's noise level
    std::vector<int> truth, sliding, full_prefix, fused, noise;
    std::vector<std::vector<int>> at_prefix(prefixes.size());
    std::vector<double> times, sliding_ttd, fused_ttd;
    std::size_t sliding_decided = 0, fused_decided = 0;
    std::size_t total = 0, done = 0;
    for (std::size_t i = 0; i < C; ++i)
      if (const auto* l = data.find(class_names[i])) total += test_trajectories(*l).size();
    for (std::size_t i = 0; i < C; ++i) {
      const auto* label = data.find(class_names[i]);
      if (!label) continue;
      for (std::size_t traj : test_trajectories(*label)) {
        truth.push_back(int(i));
        noise.push_back(label->noise[traj]);
        // Sliding windows and their vote; the running vote share of the true class.
        std::vector<int> votes;
        std::vector<double> sums(C, 0.0), share;
        std::vector<std::size_t> counts(C, 0);
        for (std::size_t s = 0; s + cw <= T; s += std::size_t(o.class_stride)) {
          copy_floats(*label, traj, s, cw, T, window);
          const double t0 = cpu_seconds(o.timing);
          if (auto e = clf.classify(window, probs)) throw std::runtime_error(*e);
          times.push_back(cpu_seconds(o.timing) - t0);
          std::size_t best = 0;
          for (std::size_t c = 0; c < C; ++c) {
            sums[c] += probs[std::size_t(cls[c])];
            if (probs[std::size_t(cls[c])] > probs[std::size_t(cls[best])]) best = c;
          }
          votes.push_back(int(best));
          ++counts[best];
          share.push_back(double(counts[i]) / double(votes.size()));
        }
        sliding.push_back(majority_vote(votes, sums, C));
        if (auto d = time_to_decision(share)) {
          ++sliding_decided;
          sliding_ttd.push_back(double(*d * std::size_t(o.class_stride) + cw));
        }
        // Incremental prefixes.
        for (std::size_t p = 0; p < prefixes.size(); ++p) {
          copy_floats(*label, traj, 0, std::min<std::size_t>(prefixes[p], std::size_t(clf.info().max_length)), T, window);
          if (auto e = clf.classify(window, probs)) throw std::runtime_error(*e);
          std::size_t best = 0;
          for (std::size_t c = 0; c < C; ++c)
            if (probs[std::size_t(cls[c])] > probs[std::size_t(cls[best])]) best = c;
          at_prefix[p].push_back(int(best));
        }
        full_prefix.push_back(at_prefix.back().back());
        // The filter fusing the classifier's sliding-window evidence over the movement.
        filt.reset();
        runtime::classifier_evidence ev(clf, C, bindings, int(cw), false);
        std::vector<double> belief;
        for (std::size_t t = 0; t < T; ++t) {
          double x[3] = {label->angle(traj, t, 0, T), label->angle(traj, t, 1, T),
                         label->angle(traj, t, 2, T)};
          ev.observe(x);
          if (!ev.evidence_at(std::int64_t(t), row)) std::fill(row.begin(), row.end(), 0.0);
          filt.step(row);
          belief.push_back(filt.label_posterior(0)[i]);
        }
        auto post = filt.label_posterior(0);
        fused.push_back(int(std::max_element(post.begin(), post.end()) - post.begin()));
        if (auto d = time_to_decision(belief)) {
          ++fused_decided;
          fused_ttd.push_back(double(*d));
        }
        progress(o, fmt::format("classify {} {}", data.name, groups[g].name), ++done, total);
      }
    }
    json entry;
    auto add = [&](const std::string& protocol, const std::vector<int>& pred) {
      json j = confusion_json(truth, pred, class_names);
      std::map<int, std::pair<std::vector<int>, std::vector<int>>> by;
      for (std::size_t k = 0; k < truth.size(); ++k) {
        by[noise[k]].first.push_back(truth[k]);
        by[noise[k]].second.push_back(pred[k]);
      }
      if (by.size() > 1)
        for (const auto& [p, tp] : by) {
          json b = confusion_json(tp.first, tp.second, class_names);
          j["by_noise"][std::to_string(p)] = {{"accuracy", b["accuracy"]}, {"macro_f1", b["macro_f1"]},
                                              {"confusion", b["confusion"]}};
        }
      entry[protocol] = j;
      confusion_figure(o, fmt::format("{}confusion-{}-{}-{}.png", prefix, data.name, groups[g].name, protocol),
                       fmt::format("{} {} ({})", groups[g].name, data.name, protocol), j);
    };
    add("sliding_window", sliding);
    add("prefix", full_prefix);
    add("filter", fused);
    auto tm = mean_and_sd_or_zero(times);
    entry["sliding_window"]["time_mean_s"] = tm.mean;
    entry["sliding_window"]["time_std_s"] = tm.sd;
    std::vector<double> acc;
    for (const auto& pp : at_prefix) {
      std::size_t c = 0;
      for (std::size_t k = 0; k < truth.size(); ++k) c += pp[k] == truth[k];
      acc.push_back(truth.empty() ? 0.0 : double(c) / double(truth.size()));
    }
    entry["prefix"]["prefix_samples"] = prefixes;
    entry["prefix"]["prefix_accuracy"] = acc;
    const auto best = std::max_element(acc.begin(), acc.end());
    entry["prefix"]["best_prefix_samples"] = prefixes[std::size_t(best - acc.begin())];
    entry["prefix"]["best_accuracy"] = *best;
    auto ttd = [&](const std::vector<double>& v, std::size_t decided) {
      auto m = mean_and_sd_or_zero(v);
      return json{{"mean_samples", m.mean}, {"std_samples", m.sd},
                  {"decided", truth.empty() ? 0.0 : double(decided) / double(truth.size())}};
    };
    entry["sliding_window"]["time_to_decision"] = ttd(sliding_ttd, sliding_decided);
    entry["filter"]["time_to_decision"] = ttd(fused_ttd, fused_decided);
    out[groups[g].name] = entry;
    timeline::series s{groups[g].name, {}, {}, std::nullopt};
    for (std::size_t p = 0; p < prefixes.size(); ++p) {
      s.x.push_back(double(prefixes[p]));
      s.y.push_back(acc[p]);
    }
    curve.lines.push_back(s);
  }
  auto png = timeline::render_line_plot(curve);
  if (!png) throw std::runtime_error("prefix figure: " + png.error());
  write_output(o, fmt::format("{}prefix-accuracy-{}.png", prefix, data.name), *png);
  return out;
}

}  // namespace maherp::eval::detail
