// Segmentation and classification scores: frame accuracy, edit score, F1@k, confusion matrices.
#include "maherp/eval/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

namespace maherp::eval {

std::vector<segment> segments_of(std::span<const int> frames, int background) {
  std::vector<segment> out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j < frames.size() && frames[j] == frames[i]) ++j;
    if (frames[i] != background)
      out.push_back({frames[i], static_cast<std::int64_t>(i), static_cast<std::int64_t>(j)});
    i = j;
  }
  return out;
}

std::vector<int> frames_of(std::span<const segment> segments, std::int64_t samples,
                           int background) {
  std::vector<int> out(static_cast<std::size_t>(std::max<std::int64_t>(samples, 0)), background);
  for (const auto& s : segments)
    for (std::int64_t t = std::max<std::int64_t>(s.start, 0); t < std::min(s.end, samples); ++t)
      out[static_cast<std::size_t>(t)] = s.label;
  return out;
}

double frame_accuracy(std::span<const int> truth, std::span<const int> predicted) {
  if (truth.empty() || truth.size() != predicted.size()) return 0.0;
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) right += truth[i] == predicted[i];
  return static_cast<double>(right) / static_cast<double>(truth.size());
}

std::size_t levenshtein(std::span<const int> a, std::span<const int> b) {
  // One row of the dynamic programme: d[j] = distance between a[0..i) and b[0..j).
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diagonal = up;
    }
  }
  return d[b.size()];
}

namespace {

std::vector<segment> by_start(std::span<const segment> s) {
  std::vector<segment> out(s.begin(), s.end());
  // Ties broken by end and label, so that instances starting together (composites of one level)
  // have the same order in the truth and the prediction whatever order the files list them in.
  std::stable_sort(out.begin(), out.end(), [](const segment& a, const segment& b) {
    return std::tie(a.start, a.end, a.label) < std::tie(b.start, b.end, b.label);
  });
  return out;
}

std::vector<int> label_sequence(std::span<const segment> s) {
  std::vector<int> out;
  for (const auto& x : by_start(s)) out.push_back(x.label);
  return out;
}

double iou(const segment& a, const segment& b) {
  const auto inter = std::max<std::int64_t>(0, std::min(a.end, b.end) - std::max(a.start, b.start));
  const auto uni = std::max(a.end, b.end) - std::min(a.start, b.start);
  return uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

}  // namespace

double edit_score(std::span<const segment> truth, std::span<const segment> predicted) {
  const auto y = label_sequence(truth), p = label_sequence(predicted);
  const std::size_t n = std::max(y.size(), p.size());
  if (n == 0) return 1.0;
  return 1.0 - static_cast<double>(levenshtein(p, y)) / static_cast<double>(n);
}

match_counts match_segments(std::span<const segment> truth, std::span<const segment> predicted,
                            double iou_threshold) {
  const auto y = by_start(truth), p = by_start(predicted);
  std::vector<bool> hit(y.size(), false);
  match_counts c;
  for (const auto& s : p) {
    double best = -1;
    std::size_t best_j = 0;
    for (std::size_t j = 0; j < y.size(); ++j) {
      if (y[j].label != s.label) continue;
      const double v = iou(s, y[j]);
      if (v > best) {
        best = v;
        best_j = j;
      }
    }
    if (best >= iou_threshold && !hit[best_j]) {
      hit[best_j] = true;
      ++c.true_positives;
    } else {
      ++c.false_positives;
    }
  }
  c.false_negatives = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), false));
  return c;
}

double f1_of(const match_counts& c) {
  if (c.true_positives == 0) return 0.0;
  const double tp = static_cast<double>(c.true_positives);
  const double precision = tp / (tp + static_cast<double>(c.false_positives));
  const double recall = tp / (tp + static_cast<double>(c.false_negatives));
  return 2 * precision * recall / (precision + recall);
}

double f1_at(std::span<const segment> truth, std::span<const segment> predicted,
             double iou_threshold) {
  return f1_of(match_segments(truth, predicted, iou_threshold));
}

std::vector<level_scores> score_tracks(const runtime::track& truth,
                                       const runtime::track& predicted, std::int64_t samples) {
  // Labels become integers by name; segments grouped by (level, stream or none).
  std::map<std::string, int> ids;
  auto id = [&](const std::string& name) {
    return ids.emplace(name, static_cast<int>(ids.size())).first->second;
  };
  using key = std::pair<int, std::optional<std::string>>;
  std::map<key, std::vector<segment>> y, p;
  auto collect = [&](const runtime::track& tr, std::map<key, std::vector<segment>>& out) {
    for (const auto& iv : tr.intervals) {
      const auto s = std::max<std::int64_t>(iv.start, 0), e = std::min(iv.end, samples);
      if (e <= s) continue;
      out[{iv.level, iv.level == 0 ? iv.stream : std::nullopt}].push_back({id(iv.label), s, e});
    }
  };
  collect(truth, y);
  collect(predicted, p);
  std::map<int, std::vector<key>> levels;
  for (const auto* m : {&y, &p})
    for (const auto& [k, v] : *m)
      if (std::find(levels[k.first].begin(), levels[k.first].end(), k) == levels[k.first].end())
        levels[k.first].push_back(k);
  std::vector<level_scores> out;
  for (const auto& [level, keys] : levels) {
    level_scores sc;
    sc.level = level;
    std::size_t right = 0, total = 0;
    double edit_sum = 0;
    match_counts c10, c25, c50;
    for (const auto& k : keys) {
      const auto& ys = y[k];
      const auto& ps = p[k];
      // Frames: the latest-starting segment covering a sample wins (frames_of writes in order).
      const auto fy = frames_of(by_start(ys), samples), fp = frames_of(by_start(ps), samples);
      for (std::size_t i = 0; i < fy.size(); ++i) right += fy[i] == fp[i];
      total += fy.size();
      edit_sum += edit_score(ys, ps);
      c10 += match_segments(ys, ps, 0.10);
      c25 += match_segments(ys, ps, 0.25);
      c50 += match_segments(ys, ps, 0.50);
      sc.truth_segments += ys.size();
      sc.predicted_segments += ps.size();
    }
    sc.frame_accuracy = total ? static_cast<double>(right) / static_cast<double>(total) : 0.0;
    sc.edit = keys.empty() ? 0.0 : edit_sum / static_cast<double>(keys.size());
    sc.f1_10 = f1_of(c10);
    sc.f1_25 = f1_of(c25);
    sc.f1_50 = f1_of(c50);
    out.push_back(sc);
  }
  return out;
}

confusion_matrix confusion(std::span<const int> truth, std::span<const int> predicted,
                           std::size_t classes) {
  confusion_matrix m;
  m.classes = classes;
  m.counts.assign(classes * classes, 0);
  const std::size_t n = std::min(truth.size(), predicted.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (truth[i] < 0 || predicted[i] < 0) continue;
    const auto a = static_cast<std::size_t>(truth[i]), b = static_cast<std::size_t>(predicted[i]);
    if (a < classes && b < classes) ++m.counts[a * classes + b];
  }
  return m;
}

std::vector<class_scores> per_class(const confusion_matrix& m) {
  std::vector<class_scores> out(m.classes);
  for (std::size_t k = 0; k < m.classes; ++k) {
    std::size_t predicted = 0, support = 0;
    for (std::size_t j = 0; j < m.classes; ++j) {
      predicted += m.at(j, k);
      support += m.at(k, j);
    }
    const double tp = static_cast<double>(m.at(k, k));
    auto& c = out[k];
    c.support = support;
    c.precision = predicted ? tp / static_cast<double>(predicted) : 0.0;
    c.recall = support ? tp / static_cast<double>(support) : 0.0;
    c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
  }
  return out;
}

double macro_f1(const confusion_matrix& m) {
  const auto scores = per_class(m);
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < m.classes; ++k) {
    std::size_t predicted = 0;
    for (std::size_t j = 0; j < m.classes; ++j) predicted += m.at(j, k);
    if (scores[k].support == 0 && predicted == 0) continue;
    sum += scores[k].f1;
    ++n;
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace maherp::eval
