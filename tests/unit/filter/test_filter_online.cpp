// On-line outputs of the filter against brute force: the projected composite belief (instances
// in progress count, their future drawn from the model), located contradiction notes, and the
// incremental fixed-lag labels against the off-line MAP over the evidence seen so far.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/sampler.hpp"
#include "model_builder.hpp"

using namespace filter_test;

namespace {

int max_duration(const tables& t) {
  int d = 1;
  for (const auto& l : t.labels)
    if (l.level == 0) d = std::max(d, l.duration.max);
  return d;
}

// The evidence followed by `extra` rows that carry no information (every label scored 0, as an
// ended stream is): the brute force over the longer horizon then draws the future from the prior.
std::vector<std::vector<double>> with_future(std::vector<std::vector<double>> ev, int extra,
                                             std::size_t labels) {
  for (int k = 0; k < extra; ++k) ev.emplace_back(labels, 0.0);
  return ev;
}

}  // namespace

TEST(FilterProjectedComposites, SingleSlotEqualsBruteForceOverTheCompletedTimeline) {
  std::mt19937_64 rng(91);
  for (int variant = 0; variant < 4; ++variant) {
    stream_spec sp;
    sp.labels = 3;
    sp.min_lo = 1;
    sp.min_hi = 2;
    sp.extra = 3;
    sp.end_weight = variant == 2 ? 0.2 : 0.0;
    auto t = random_tables(rng, {sp});
    // Hull bounds narrower than the labels' supports, so that completion matters; in variant 3
    // wider (every instance in progress completes: the projection weights are all 1).
    add_composite(t, "busy", {{t.streams[0].labels[0], t.streams[0].labels[1]}}, {equals_mask},
                  variant == 3 ? 1 : 2, variant == 3 ? 100 : 3);
    const int T = 5;
    auto ev = random_evidence(rng, t, T, 1.0);
    // Where the stream may end, scores around 0 keep the labels as likely as `ended`.
    if (variant == 2)
      for (auto& row : ev)
        for (double& x : row) x += 3.0;
    const int H = max_duration(t) + 1;  // the segment covering T - 1 closes within H samples
    const auto bf = brute_force(t, with_future(ev, H, t.label_count()), true);
    filter_options o;
    if (variant == 1) o.mode = filter_mode::factorised;  // one stream: the same chain
    filter f(t, o);
    for (const auto& row : ev) f.step(row);
    const double ref = bf_in_instance(t, bf, 0, T - 1);
    SCOPED_TRACE(variant);
    EXPECT_NEAR(f.composite_projected(1)[0], ref, 1e-9);
    EXPECT_GT(ref, 0.01);
    // Not the belief in instances as they stand (the case tells the two apart).
    if (variant != 3) EXPECT_GT(std::abs(f.composite_active(1)[0] - ref), 1e-3);
  }
}

TEST(FilterProjectedComposites, TwoStreamsExactModeWithACrossStreamRule) {
  std::mt19937_64 rng(92);
  stream_spec sp;
  sp.labels = 2;
  sp.min_lo = 1;
  sp.min_hi = 2;
  sp.extra = 1;
  auto t = random_tables(rng, {sp, sp});
  // A soft rule across the streams: stream 1's first label during stream 0's first.
  add_soft(t, t.streams[1].labels[0], t.streams[0].labels[0],
           static_cast<relation_mask>(bit(4) | bit(6)), 0.9);
  add_composite(t, "hold", {{t.streams[0].labels[0]}}, {equals_mask}, 2, 2);
  const int T = 4;
  const auto ev = random_evidence(rng, t, T, 1.0);
  const int H = max_duration(t) + 1;
  const auto bf = brute_force(t, with_future(ev, H, t.label_count()), true);
  filter f(t);
  ASSERT_EQ(f.mode(), filter_mode::exact);
  for (const auto& row : ev) f.step(row);
  const double ref = bf_in_instance(t, bf, 0, T - 1);
  EXPECT_NEAR(f.composite_projected(1)[0], ref, 1e-9);
  EXPECT_GT(ref, 0.01);
}

TEST(FilterProjectedComposites, MultiSlotCompositesWithoutMonteCarloSamplesAreNotProjected) {
  std::mt19937_64 rng(93);
  stream_spec sp;
  sp.labels = 2;
  auto t = random_tables(rng, {sp});
  add_composite(t, "pair", {{t.streams[0].labels[0]}, {t.streams[0].labels[1]}},
                {equals_mask, bit(1), bit(8), equals_mask}, 2, 9);
  filter_options o;
  o.composite_samples = 0;
  filter f(t, o);
  f.step(random_evidence(rng, t, 1)[0]);
  EXPECT_TRUE(std::isnan(f.composite_projected(1)[0]));
}

TEST(FilterContradictions, NotesSayWhichSampleAndWhichStream) {
  std::mt19937_64 rng(94);
  stream_spec sp;
  sp.labels = 2;
  for (int variant = 0; variant < 2; ++variant) {
    auto t = random_tables(rng, {sp, sp});
    filter_options o;
    o.mode = variant == 0 ? filter_mode::exact : filter_mode::factorised;
    filter f(t, o);
    ASSERT_EQ(f.mode(), o.mode);
    auto ev = random_evidence(rng, t, 6, 1.0);
    const double ninf = -std::numeric_limits<double>::infinity();
    // Sample 2: every label of stream 1 impossible (the stream cannot have ended).
    for (int l : t.streams[1].labels) ev[2][static_cast<std::size_t>(l)] = ninf;
    // Sample 4: a malformed row.
    ev[4][0] = std::numeric_limits<double>::quiet_NaN();
    for (const auto& row : ev) f.step(row);
    SCOPED_TRACE(variant);
    ASSERT_EQ(f.contradictions().size(), 2u);
    const auto notes = f.contradiction_notes();
    ASSERT_EQ(notes.size(), 2u);
    EXPECT_EQ(notes[0].sample, 2);
    EXPECT_EQ(notes[0].stream, 1);
    EXPECT_FALSE(notes[0].malformed);
    EXPECT_EQ(notes[1].sample, 4);
    EXPECT_EQ(notes[1].stream, -1);
    EXPECT_TRUE(notes[1].malformed);
    f.reset();
    EXPECT_TRUE(f.contradiction_notes().empty());
  }
}

namespace {

// The label of `stream` at sample u among segments (-1 when none covers u: the stream ended).
int label_at(const std::vector<bf_segment>& segs, int stream, std::int64_t u) {
  for (const auto& sg : segs)
    if (sg.stream == stream && sg.start <= u && u < sg.end) return sg.label;
  return -1;
}

}  // namespace

TEST(FilterFixedLag, IncrementalLabelsEqualTheBruteForceMapOfEachPrefix) {
  std::mt19937_64 rng(95);
  // How many of the checked samples the brute-force MAP of their prefix leaves to `ended` (read
  // from the brute force, which shares no code with the filter): both answers of
  // fixed_lag_labels are compared, and a change of the generated case shows here.
  const std::map<int, int> want_ended{{1, 4}, {3, 4}};
  for (int lag : {1, 3}) {
    stream_spec sp;
    sp.labels = 3;
    sp.min_hi = 2;
    sp.extra = 2;
    sp.end_weight = 0.15;
    const auto t = random_tables(rng, {sp});
    auto ev = random_evidence(rng, t, 8, 1.5);
    for (auto& row : ev)
      for (double& x : row) x += 2.5;  // labels about as likely as `ended`
    filter_options o;
    o.lag = lag;
    filter f(t, o);
    int checked = 0, ended = 0;
    for (std::size_t k = 0; k < ev.size(); ++k) {
      f.step(ev[k]);
      const auto got = fixed_lag_labels(f);
      const std::int64_t at = static_cast<std::int64_t>(k) - lag;
      if (at < 0) {
        EXPECT_EQ(got[0], -1);
        continue;
      }
      const std::vector<std::vector<double>> prefix(ev.begin(),
                                                    ev.begin() + static_cast<std::ptrdiff_t>(k + 1));
      const auto bf = brute_force(t, prefix);
      const int want = label_at(bf.map_segments, 0, at);
      SCOPED_TRACE(testing::Message() << "lag " << lag << " t " << k);
      EXPECT_EQ(got[0], want);
      ++checked;
      if (want < 0) ++ended;
    }
    EXPECT_EQ(checked, static_cast<int>(ev.size()) - lag);
    EXPECT_EQ(ended, want_ended.at(lag)) << "lag " << lag;
    EXPECT_GT(ended, 0);
    EXPECT_LT(ended, checked);
  }
}

TEST(FilterFixedLag, FactorisedStreamsWithAContradictionEqualTheOfflineViterbiOfEachPrefix) {
  std::mt19937_64 rng(96);
  stream_spec sp;
  sp.labels = 3;
  sp.min_hi = 3;
  sp.extra = 4;
  sp.end_weight = 0;  // so that stream 1 cannot explain the impossible sample by ending
  const auto t = random_tables(rng, {sp, sp});
  auto ev = random_evidence(rng, t, 40, 2.0);
  // A contradiction at sample 17 on stream 1: the record is cut there.
  for (int l : t.streams[1].labels)
    ev[17][static_cast<std::size_t>(l)] = -std::numeric_limits<double>::infinity();
  const int lag = 5;
  filter_options o;
  o.mode = filter_mode::factorised;
  o.lag = lag;
  filter f(t, o);
  filter_options off = o;
  off.lag = 0;
  int cut_crossed = 0;
  for (std::size_t k = 0; k < ev.size(); ++k) {
    f.step(ev[k]);
    const auto got = fixed_lag_labels(f);
    const std::int64_t at = static_cast<std::int64_t>(k) - lag;
    if (at < 0) continue;
    // The off-line reference: the segment Viterbi over samples 0 .. k of a filter that saw the
    // same evidence.
    filter g(t, off);
    for (std::size_t u = 0; u <= k; ++u) g.step(ev[u]);
    std::vector<bf_segment> segs;
    for (const auto& r : map_segmentation(g, false))
      if (r.level == 0) segs.push_back({r.stream, r.label, r.start, r.end});
    SCOPED_TRACE(testing::Message() << "t " << k);
    for (int s = 0; s < 2; ++s) EXPECT_EQ(got[static_cast<std::size_t>(s)], label_at(segs, s, at));
    if (at < 17 && static_cast<std::int64_t>(k) >= 17) ++cut_crossed;
  }
  EXPECT_EQ(f.contradictions().size(), 1u);
  EXPECT_EQ(cut_crossed, lag);  // windows across the cut were checked
}

TEST(FilterSurvival, PerStepNormalisersAndTheSurvivalInBothModes) {
  std::mt19937_64 rng(97);
  stream_spec sp;
  sp.labels = 2;
  sp.min_hi = 2;
  sp.extra = 2;
  auto t = random_tables(rng, {sp, sp});
  // A trap on stream 0 (dead ends in both modes): its first label may be followed by nothing
  // (hard same-stream rules exclude `meets` into either label, and no row has `end`), so a
  // segment of it at its maximum duration has no successor. And a soft cross-stream rule.
  const int trap = t.streams[0].labels[0];
  for (int l : t.streams[0].labels)
    add_hard(t, trap, l, static_cast<relation_mask>(all_relations & ~bit(1)));
  add_soft(t, t.streams[1].labels[0], t.streams[0].labels[1],
           static_cast<relation_mask>(bit(4) | bit(6)), 0.8);
  const int T = 30;
  const std::vector<std::vector<double>> neutral(T, std::vector<double>(t.label_count(), 0.0));
  const auto ev = random_evidence(rng, t, T, 1.0);
  double log_p[2] = {0, 0};
  for (int mode = 0; mode < 2; ++mode) {
    filter_options o;
    o.mode = mode == 0 ? filter_mode::exact : filter_mode::factorised;
    SCOPED_TRACE(mode);
    // Evidence that says nothing has probability 1: the survival cancels the lost mass exactly
    // (in factorised mode the zero-evidence recursion is the same recursion).
    filter f(t, o);
    for (const auto& row : neutral) f.step(row);
    EXPECT_NEAR(f.log_evidence(), 0.0, 1e-9);
    EXPECT_LT(f.log_survival(), -0.1);  // dead ends do occur
    // The per-step normalisers sum to log p(X).
    filter g(t, o);
    double sum = 0;
    for (const auto& row : ev) {
      g.step(row);
      sum += g.last_log_normaliser();
      EXPECT_LT(g.last_log_normaliser(), 50.0);
    }
    EXPECT_NEAR(sum, g.log_evidence(), 1e-9);
    log_p[mode] = g.log_evidence();
  }
  // The mean-field log p(X) stays close to the exact one on this model (docs/filter.md: at most
  // 0.01 nats per sample; measured 0.0002).
  RecordProperty("log_p_exact", std::to_string(log_p[0]));
  RecordProperty("log_p_factorised", std::to_string(log_p[1]));
  std::printf("log p exact %.6f factorised %.6f per sample %.4f\n", log_p[0], log_p[1],
              std::abs(log_p[0] - log_p[1]) / T);
  EXPECT_LT(std::abs(log_p[0] - log_p[1]) / T, 0.01);
}

TEST(FilterSmoothing, KeptCheckpointsGiveTheSameSmoothedMarginalsAsTheBruteForce) {
  std::mt19937_64 rng(98);
  stream_spec sp;
  sp.labels = 3;
  sp.min_hi = 2;
  sp.extra = 3;
  sp.end_weight = 0.1;
  const auto t = random_tables(rng, {sp});
  auto ev = random_evidence(rng, t, 8, 1.5);
  for (auto& row : ev)
    for (double& x : row) x += 2.5;
  const auto bf = brute_force(t, ev, true);
  // Reference: P(label at u | X_0..T-1) over the brute-force posterior paths.
  const std::size_t W = t.streams[0].labels.size() + 1;
  std::vector<double> ref(ev.size() * W, 0.0);
  double total = 0;
  for (const auto& [segs, w] : bf.paths) {
    total += w;
    for (std::size_t u = 0; u < ev.size(); ++u) {
      const int l = label_at(segs, 0, static_cast<std::int64_t>(u));
      const auto& ls = t.streams[0].labels;
      const std::size_t col =
          l < 0 ? W - 1 : static_cast<std::size_t>(std::find(ls.begin(), ls.end(), l) - ls.begin());
      ref[u * W + col] += w;
    }
  }
  for (double& x : ref) x /= total;
  for (std::int64_t history : {8, 9, 30}) {
    filter_options o;
    o.history = history;  // checkpoints every ceil(sqrt(history)) samples
    o.smoothing_checkpoints = true;
    filter f(t, o);
    for (const auto& row : ev) f.step(row);
    const auto sm = smooth(f);
    ASSERT_EQ(sm.streams[0].size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k)
      EXPECT_NEAR(sm.streams[0][k], ref[k], 1e-9) << "history " << history << " entry " << k;
  }
}
