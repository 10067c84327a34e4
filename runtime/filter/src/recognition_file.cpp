// The filter over an evidence table, gathered into an intervals file (see recognition_file.hpp).
#include "maherp/runtime/recognition_file.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace maherp::runtime {
namespace {

double probability(double x) { return std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 0.0; }

// Rows that sum to 1 within rounding: tiny negative values and drift removed.
void normalise_row(std::span<double> row) {
  double sum = 0;
  for (double& x : row) {
    x = probability(x);
    sum += x;
  }
  if (sum > 0)
    for (double& x : row) x /= sum;
  else
    row.back() = 1.0;  // nothing believed: all mass on the reserved column
}

}  // namespace

interval to_interval(const tables& t, const recognised_interval& r) {
  interval iv;
  iv.label = t.labels[static_cast<std::size_t>(r.label)].name;
  iv.level = r.level;
  if (r.stream >= 0) iv.stream = t.streams[static_cast<std::size_t>(r.stream)].name;
  iv.start = r.start;
  iv.end = r.end;
  iv.confidence = probability(r.confidence);
  return iv;
}

namespace {

// One block of beliefs per stream: its labels, then `ended`.
std::vector<beliefs> stream_belief_blocks(const tables& t, const std::vector<std::string>& names,
                                          std::int64_t T) {
  const std::size_t S = t.streams.size();
  std::vector<beliefs> stream_blocks(S);
  for (std::size_t s = 0; s < S; ++s) {
    auto& b = stream_blocks[s];
    b.track = "inferred";
    b.stream = t.streams[s].name;
    for (int l : t.streams[s].labels) b.labels.push_back(names[static_cast<std::size_t>(l)]);
    b.labels.emplace_back(beliefs_ended_column);
    b.values.reserve(static_cast<std::size_t>(T) * b.labels.size());
  }
  return stream_blocks;
}

// One block per level >= 1 with labels: its labels, then `none`; level_ok true for each.
std::vector<beliefs> level_belief_blocks(const tables& t, const std::vector<std::string>& names,
                                         std::int64_t T, std::vector<bool>& level_ok) {
  std::vector<beliefs> level_blocks;
  for (std::size_t h = 1; h < t.levels.size(); ++h) {
    beliefs b;
    b.track = "inferred";
    b.level = static_cast<int>(h);
    for (int l : t.levels[h].labels) b.labels.push_back(names[static_cast<std::size_t>(l)]);
    if (b.labels.empty()) continue;
    b.labels.emplace_back(beliefs_none_column);
    b.values.reserve(static_cast<std::size_t>(T) * b.labels.size());
    level_blocks.push_back(std::move(b));
    level_ok.push_back(true);
  }
  return level_blocks;
}

// The streams' smoothed beliefs in place of the filtered ones, where they were computed.
void use_smoothed(const filter& f, const tables& t, std::int64_t T, std::vector<beliefs>& blocks,
                  std::vector<std::string>& notes) {
  const auto sm = smooth(f);
  for (std::size_t s = 0; s < blocks.size() && s < sm.streams.size(); ++s) {
    auto& b = blocks[s];
    if (sm.samples != T || sm.streams[s].size() != static_cast<std::size_t>(T) * b.labels.size()) {
      notes.push_back(
          fmt::format("smoothed beliefs of stream '{}' are not available: "
                      "filtered ones written",
                      t.streams[s].name));
      continue;
    }
    b.values = sm.streams[s];
    for (std::int64_t time = 0; time < T; ++time)
      normalise_row(std::span<double>(b.values).subspan(
          static_cast<std::size_t>(time) * b.labels.size(), b.labels.size()));
  }
}

// Runs of equal labels as intervals; sample u's label is the MAP label at u given the evidence
// up to u + lag (the last lag samples have none yet). Confidence: the mean over the run's samples
// of the fixed-lag posterior of its label (1 where that is not computed).
track fixed_lag_runs(const tables& t, const std::vector<std::string>& names,
                     const std::vector<std::vector<int>>& lag_labels,
                     const std::vector<std::vector<double>>& lag_confidence) {
  track fixed{std::string(fixed_lag_track), {}};
  for (std::size_t s = 0; s < lag_labels.size(); ++s) {
    const auto& v = lag_labels[s];
    const auto& cv = lag_confidence[s];
    std::size_t from = 0;
    for (std::size_t u = 1; u <= v.size(); ++u) {
      if (u < v.size() && v[u] == v[from]) continue;
      if (v[from] >= 0) {
        double sum = 0;
        bool known = true;
        for (std::size_t k = from; k < u; ++k) {
          known = known && cv[k] >= 0;
          sum += cv[k];
        }
        interval iv;
        iv.label = names[static_cast<std::size_t>(v[from])];
        iv.level = 0;
        iv.stream = t.streams[s].name;
        iv.start = static_cast<std::int64_t>(from);
        iv.end = static_cast<std::int64_t>(u);
        iv.confidence = known ? probability(sum / static_cast<double>(u - from)) : 1.0;
        fixed.intervals.push_back(std::move(iv));
      }
      from = u;
    }
  }
  std::sort(fixed.intervals.begin(), fixed.intervals.end(),
            [](const interval& a, const interval& b) {
              return std::tie(a.start, a.stream) < std::tie(b.start, b.stream);
            });
  return fixed;
}

// One sample's row of each level's composite beliefs: the projected belief (instances in
// progress count) where it is computed, else the belief in instances as they stand at t (the Monte
// Carlo off: NaN); a level whose beliefs are not finite is dropped.
void append_level_rows(const filter& f, std::vector<beliefs>& level_blocks,
                       std::vector<bool>& level_ok) {
  for (std::size_t k = 0; k < level_blocks.size(); ++k) {
    if (!level_ok[k]) continue;
    auto& b = level_blocks[k];
    const auto projected = f.composite_projected(*b.level);
    const auto active = f.composite_active(*b.level);
    const std::size_t n = b.labels.size() - 1;
    double sum = 0;
    bool finite = active.size() == n && projected.size() == n;
    for (std::size_t j = 0; j < n && finite; ++j) {
      const double v = std::isfinite(projected[j]) ? projected[j] : active[j];
      finite = std::isfinite(v);
      sum += finite ? probability(v) : 0.0;
    }
    if (!finite) {
      level_ok[k] = false;
      continue;
    }
    const double scale = sum > 1 ? 1.0 / sum : 1.0;
    for (std::size_t j = 0; j < n; ++j)
      b.values.push_back(probability(std::isfinite(projected[j]) ? projected[j] : active[j]) *
                         scale);
    b.values.push_back(std::max(0.0, 1.0 - sum * scale));
  }
}

}  // namespace

recognition_result run_recognition(const tables& t, const evidence_table& e,
                                   const recognition_options& o) {
  recognition_result out;
  const std::int64_t T = e.samples();
  filter_options fo = o.filter;
  fo.history = std::max<std::int64_t>(fo.history, T);
  fo.smoothing_checkpoints = true;  // the confidences' smoothing skips a forward pass
  filter f(t, fo);
  out.mode = f.mode();

  intervals_file& file = out.file;
  file.task = t.task;
  file.dt = t.dt;
  std::vector<std::string> names;
  for (const auto& l : t.labels) names.push_back(l.name);
  file.labels = names;

  // Blocks: streams first, then levels >= 1.
  const std::size_t S = t.streams.size();
  std::vector<beliefs> stream_blocks = stream_belief_blocks(t, names, T);
  std::vector<bool> level_ok;
  std::vector<beliefs> level_blocks = level_belief_blocks(t, names, T, level_ok);

  // Fixed-lag labels: after sample `time`, the MAP label of every stream at time - lag: a
  // traceback of at most lag samples where the Viterbi advances with every step; where it does
  // not (exact mode whose back-pointers would not fit) each call reruns it, so it is done only
  // where that stays small.
  const std::int64_t lag = fo.lag;
  const std::size_t product_states = f.product_state_count();
  bool lagged = lag > 0;
  if (lagged && !f.fixed_lag_online() &&
      static_cast<double>(T) * static_cast<double>(T) * static_cast<double>(product_states) >
          1e10) {
    lagged = false;
    out.notes.push_back(
        "fixed-lag labels are not written: in exact mode over several streams each sample would "
        "rerun the Viterbi over the whole record");
  }
  std::vector<std::vector<int>> lag_labels(lagged ? t.streams.size() : 0);
  for (auto& v : lag_labels) v.reserve(static_cast<std::size_t>(std::max<std::int64_t>(T - lag, 0)));
  // Per sample: P(its fixed-lag label | X_0:u+lag) (fixed-lag smoothing; -1 where not computed).
  std::vector<std::vector<double>> lag_confidence(lag_labels.size());
  for (auto& v : lag_confidence)
    v.reserve(static_cast<std::size_t>(std::max<std::int64_t>(T - lag, 0)));

  for (std::int64_t time = 0; time < T; ++time) {
    f.step(e.row(time));
    if (lagged && time >= lag) {
      const auto labels = fixed_lag_labels(f);
      for (std::size_t s = 0; s < lag_labels.size(); ++s) {
        lag_labels[s].push_back(labels[s]);
        const auto post = f.fixed_lag_posterior(static_cast<int>(s));
        const auto& sl = t.streams[s].labels;
        const auto at = labels[s] < 0 ? sl.size()
                                      : static_cast<std::size_t>(
                                            std::find(sl.begin(), sl.end(), labels[s]) - sl.begin());
        lag_confidence[s].push_back(at < post.size() ? post[at] : -1.0);
      }
    }
    for (std::size_t s = 0; s < S; ++s) {
      auto& b = stream_blocks[s];
      const auto post = f.label_posterior(static_cast<int>(s));
      const std::size_t at = b.values.size();
      for (std::size_t j = 0; j + 1 < b.labels.size(); ++j)
        b.values.push_back(j < post.size() ? post[j] : 0.0);
      b.values.push_back(f.stream_ended_probability(static_cast<int>(s)));
      normalise_row(std::span<double>(b.values).subspan(at, b.labels.size()));
    }
    append_level_rows(f, level_blocks, level_ok);
  }
  out.log_evidence = f.log_evidence();
  for (auto c : f.contradictions()) out.contradictions.push_back(c);
  for (const auto& c : f.contradiction_notes()) out.contradiction_notes.push_back(c);
  out.notes = f.notes();

  if (o.smooth && T > 0) use_smoothed(f, t, T, stream_blocks, out.notes);

  track inferred{"inferred", {}};
  for (const auto& r : map_segmentation(f)) inferred.intervals.push_back(to_interval(t, r));
  track predicted{"predicted", {}};
  if (o.horizon > 0 && T > 0)
    for (const auto& r : predict(f, o.horizon).intervals)
      if (r.end > r.start) predicted.intervals.push_back(to_interval(t, r));
  out.inferred_count = inferred.intervals.size();
  out.predicted_count = predicted.intervals.size();
  file.tracks.push_back(std::move(inferred));
  file.tracks.push_back(std::move(predicted));
  if (lagged) {
    track fixed = fixed_lag_runs(t, names, lag_labels, lag_confidence);
    out.fixed_lag_count = fixed.intervals.size();
    file.tracks.push_back(std::move(fixed));
  }

  if (T > 0) {
    for (auto& b : stream_blocks) file.belief_sets.push_back(std::move(b));
    for (std::size_t k = 0; k < level_blocks.size(); ++k) {
      if (level_ok[k])
        file.belief_sets.push_back(std::move(level_blocks[k]));
      else
        out.notes.push_back(fmt::format(
            "composite beliefs of level {} are not available (not finite): no belief strip",
            *level_blocks[k].level));
    }
  }
  return out;
}

std::string write_recognition(const tables& t, const intervals_file& file,
                              const std::vector<contradiction>& contradictions) {
  std::string text = write_intervals(file);
  if (contradictions.empty()) return text;
  // The writer's document ends in "}\n": the field goes before that brace.
  const auto close = text.rfind('}');
  if (close == std::string::npos) return text;
  std::string field = ",\n  \"x-contradictions\": [\n";
  for (std::size_t k = 0; k < contradictions.size(); ++k) {
    const auto& c = contradictions[k];
    const bool named = c.stream >= 0 && static_cast<std::size_t>(c.stream) < t.streams.size();
    const std::string stream =
        named ? nlohmann::json(t.streams[static_cast<std::size_t>(c.stream)].name).dump() : "null";
    const char* note =
        c.malformed ? "the evidence row holds NaN or +inf: no information used at this sample"
        : named     ? "the evidence of this stream contradicts the model: the stream restarted "
                      "from the prior"
                    : "the evidence of the streams together contradicts the model: every stream "
                      "restarted from the prior";
    field += fmt::format("    {{\"sample\": {}, \"stream\": {}, \"note\": \"{}\"}}{}\n",
                         c.sample, stream, note, k + 1 < contradictions.size() ? "," : "");
  }
  field += "  ]\n";
  // Strip the line end before the closing brace so the field follows the last member.
  std::size_t at = close;
  while (at > 0 && (text[at - 1] == '\n' || text[at - 1] == ' ')) --at;
  text.replace(at, close - at, field);
  return text;
}

}  // namespace maherp::runtime
