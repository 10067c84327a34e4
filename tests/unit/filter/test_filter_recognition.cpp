// Recognition and prediction: Viterbi against the brute-force argmax, prediction against Monte
// Carlo rollouts, composite beliefs against the brute-force posterior (exactly for a single
// slot, within the reported standard errors for the Monte Carlo of several slots).
#include <gtest/gtest.h>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;

#include <map>

#include "maherp/runtime/sampler.hpp"

namespace {

std::vector<bf_segment> level0_of(const std::vector<recognised_interval>& r) {
  std::vector<bf_segment> out;
  for (const auto& x : r)
    if (x.level == 0) out.push_back({x.stream, x.label, x.start, x.end});
  std::sort(out.begin(), out.end(), [](const bf_segment& a, const bf_segment& b) {
    return std::tie(a.stream, a.start) < std::tie(b.stream, b.start);
  });
  return out;
}

void expect_same_segments(std::vector<bf_segment> a, std::vector<bf_segment> b) {
  std::sort(a.begin(), a.end(), [](const bf_segment& x, const bf_segment& y) {
    return std::tie(x.stream, x.start) < std::tie(y.stream, y.start);
  });
  std::sort(b.begin(), b.end(), [](const bf_segment& x, const bf_segment& y) {
    return std::tie(x.stream, x.start) < std::tie(y.stream, y.start);
  });
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].stream, b[k].stream);
    EXPECT_EQ(a[k].label, b[k].label);
    EXPECT_EQ(a[k].start, b[k].start);
    EXPECT_EQ(a[k].end, b[k].end);
  }
}

}  // namespace

TEST(FilterRecognition, ViterbiEqualsBruteForceArgmax) {
  std::mt19937_64 rng(71);
  for (int trial = 0; trial < 6; ++trial) {
    stream_spec sp;
    sp.labels = 3;
    sp.min_hi = 2;
    sp.extra = 3;
    sp.end_weight = trial % 3 == 2 ? 0.2 : 0.0;
    std::vector<stream_spec> specs{sp};
    if (trial >= 3) {
      sp.labels = 2;
      specs = {sp, sp};
    }
    auto t = random_tables(rng, specs);
    if (trial >= 3) {
      add_hard(t, t.streams[0].labels[0], t.streams[1].labels[0],
               static_cast<relation_mask>(all_relations & ~(bit(2) | bit(9))));
      add_soft(t, t.streams[0].labels[1], t.streams[1].labels[1], bit(4) | bit(11), 0.8);
    } else {
      add_soft(t, t.streams[0].labels[0], t.streams[0].labels[1], bit(1), 0.9);
    }
    auto ev = random_evidence(rng, t, trial >= 3 ? 7 : 9, 2.0);
    const auto bf = brute_force(t, ev);
    filter f(t);
    ASSERT_EQ(f.mode(), filter_mode::exact);
    for (const auto& row : ev) f.step(row);
    SCOPED_TRACE(trial);
    expect_same_segments(level0_of(map_segmentation(f)), bf.map_segments);
    // Fixed lag 0 at the end: the MAP labels at the last sample.
    const auto fl = fixed_lag_labels(f);
    for (const auto& sg : bf.map_segments)
      if (sg.end == static_cast<std::int64_t>(ev.size()))
        EXPECT_EQ(fl[static_cast<std::size_t>(sg.stream)], sg.label);
    // Lag 2: the MAP label at sample T - 3 given the evidence up to T - 1.
    filter_options lagged;
    lagged.lag = 2;
    filter g(t, lagged);
    for (const auto& row : ev) g.step(row);
    const auto fl2 = fixed_lag_labels(g);
    const std::int64_t at = static_cast<std::int64_t>(ev.size()) - 3;
    for (const auto& sg : bf.map_segments)
      if (sg.start <= at && at < sg.end)
        EXPECT_EQ(fl2[static_cast<std::size_t>(sg.stream)], sg.label);
  }
}

// Weak evidence, so that the duration and transition terms decide the argmax.
TEST(FilterRecognition, SegmentViterbiEqualsBruteForceArgmaxUnderWeakEvidence) {
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 16; ++trial) {
    stream_spec sp;
    sp.labels = 2 + trial % 2;
    sp.min_hi = 3;
    sp.extra = 4;
    sp.end_weight = trial % 4 == 3 ? 0.2 : 0.0;
    auto t = random_tables(rng, {sp});
    if (trial % 3 == 1) add_soft(t, t.streams[0].labels[0], t.streams[0].labels[1], bit(1), 0.2);
    auto ev = random_evidence(rng, t, 10, 0.4);
    const auto bf = brute_force(t, ev);
    filter f(t);
    for (const auto& row : ev) f.step(row);
    SCOPED_TRACE(trial);
    expect_same_segments(level0_of(map_segmentation(f)), bf.map_segments);
  }
}

TEST(FilterRecognition, SmoothedMarginalsEqualBruteForcePosterior) {
  std::mt19937_64 rng(72);
  for (int streams = 1; streams <= 2; ++streams) {
    stream_spec sp;
    sp.labels = 2;
    sp.min_hi = 2;
    sp.extra = 2;
    sp.end_weight = streams == 1 ? 0.2 : 0.0;
    auto t = random_tables(rng, std::vector<stream_spec>(static_cast<std::size_t>(streams), sp));
    if (streams == 2)
      add_hard(t, t.streams[0].labels[0], t.streams[1].labels[1],
               static_cast<relation_mask>(all_relations & ~(bit(3) | bit(10) | bit(6))));
    const int T = streams == 1 ? 10 : 7;
    auto ev = random_evidence(rng, t, T, 1.5);
    const auto bf = brute_force(t, ev, true);
    filter f(t);
    for (const auto& row : ev) f.step(row);
    const auto sm = smooth(f);
    ASSERT_EQ(sm.samples, T);
    // Reference: label frequencies over the weighted complete paths.
    double total = 0;
    for (const auto& p : bf.paths) total += p.second;
    for (int s = 0; s < streams; ++s)
      for (int u = 0; u < T; ++u)
        for (std::size_t i = 0; i < 2; ++i) {
          double ref = 0;
          for (const auto& [segs, w] : bf.paths)
            for (const auto& sg : segs)
              if (sg.stream == s && sg.start <= u && u < sg.end &&
                  sg.label == t.streams[static_cast<std::size_t>(s)].labels[i])
                ref += w;
          EXPECT_NEAR(sm.streams[static_cast<std::size_t>(s)]
                                [static_cast<std::size_t>(u) * 3 + static_cast<std::size_t>(i)],
                      ref / total, 1e-9);
        }
  }
}

TEST(FilterRecognition, SingleStreamSmoothingEqualsBruteForcePosterior) {
  std::mt19937_64 rng(78);
  stream_spec sp;
  sp.labels = 3;
  sp.min_hi = 2;
  sp.extra = 3;
  sp.end_weight = 0.1;
  auto t = random_tables(rng, {sp});
  add_soft(t, t.streams[0].labels[0], t.streams[0].labels[1], bit(1), 0.8);
  const int T = 10;  // checkpoints every 4 samples
  auto ev = random_evidence(rng, t, T, 1.5);
  for (auto& row : ev)
    for (double& x : row) x += 3;  // keep the stream active
  const auto bf = brute_force(t, ev, true);
  filter f(t);
  for (const auto& row : ev) f.step(row);
  const auto sm = smooth(f);
  double total = 0;
  for (const auto& p : bf.paths) total += p.second;
  for (int u = 0; u < T; ++u) {
    std::vector<double> ref(4, 0.0);
    for (const auto& [segs, w] : bf.paths) {
      bool active = false;
      for (const auto& sg : segs)
        if (sg.start <= u && u < sg.end) {
          const auto& L = t.streams[0].labels;
          ref[static_cast<std::size_t>(std::find(L.begin(), L.end(), sg.label) - L.begin())] += w;
          active = true;
        }
      if (!active) ref[3] += w;
    }
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_NEAR(sm.streams[0][static_cast<std::size_t>(u) * 4 + i], ref[i] / total, 1e-9)
          << u << " " << i;
  }
}

// Long durations (about 4 500 (label, run length) states): the per-stream smoothing walks each
// checkpoint block back in sub-blocks that fit in the cache (three per block here), recomputing
// their forward vectors; it must agree with the sparse-chain smoothing of exact mode, with and
// without the filter's own checkpoints.
TEST(FilterRecognition, SingleStreamSmoothingInSubBlocksEqualsTheSparseChainSmoothing) {
  std::mt19937_64 rng(81);
  stream_spec sp;
  sp.labels = 3;
  sp.min_lo = 1;
  sp.min_hi = 2;
  sp.end_weight = 0.1;
  auto t = random_tables(rng, {sp});
  for (int l : t.streams[0].labels) {
    auto& d = t.labels[static_cast<std::size_t>(l)].duration;
    d.min = 1;
    d.max = 1500;
    d.pmf = random_simplex(rng, 1500);
    derive_duration(d);
  }
  const int T = 900;  // blocks of 30 samples
  auto ev = random_evidence(rng, t, T, 1.5);
  for (auto& row : ev)
    for (double& x : row) x += 3;
  filter_options exact;
  exact.mode = filter_mode::exact;
  filter fe(t, exact);
  ASSERT_GT(fe.product_state_count(), 4000u);
  for (const auto& row : ev) fe.step(row);
  const auto ref = smooth(fe);
  ASSERT_EQ(ref.streams[0].size(), static_cast<std::size_t>(T) * 4);
  for (bool kept : {true, false}) {
    filter_options o;
    o.history = T;
    o.smoothing_checkpoints = kept;
    filter f(t, o);
    for (const auto& row : ev) f.step(row);
    const auto sm = smooth(f);
    ASSERT_EQ(sm.streams[0].size(), ref.streams[0].size());
    double worst = 0;
    for (std::size_t k = 0; k < ref.streams[0].size(); ++k)
      worst = std::max(worst, std::abs(sm.streams[0][k] - ref.streams[0][k]));
    EXPECT_LT(worst, 1e-9) << (kept ? "with" : "without") << " the filter's checkpoints";
  }
}

// Fixed durations (the kernels skip g where it is 1): the per-stream smoothing agrees with the
// sparse-chain smoothing of exact mode.
TEST(FilterRecognition, SingleStreamSmoothingWithFixedDurationsEqualsTheSparseChainSmoothing) {
  std::mt19937_64 rng(82);
  stream_spec sp;
  sp.labels = 5;
  sp.min_lo = 9;
  sp.min_hi = 30;
  sp.extra = 0;
  sp.end_weight = 0.05;
  auto t = random_tables(rng, {sp});
  auto& d = t.labels[static_cast<std::size_t>(t.streams[0].labels[1])].duration;
  d.min = 4;
  d.max = 25;
  d.pmf = random_simplex(rng, 22);
  derive_duration(d);
  const int T = 300;
  auto ev = random_evidence(rng, t, T, 1.0);
  for (auto& row : ev)
    for (double& x : row) x += 3;
  filter_options exact;
  exact.mode = filter_mode::exact;
  filter fe(t, exact);
  for (const auto& row : ev) fe.step(row);
  const auto ref = smooth(fe);
  filter_options o;
  o.history = T;
  o.smoothing_checkpoints = true;
  filter f(t, o);
  for (const auto& row : ev) f.step(row);
  const auto sm = smooth(f);
  ASSERT_EQ(sm.streams[0].size(), static_cast<std::size_t>(T) * 6);
  ASSERT_EQ(ref.streams[0].size(), sm.streams[0].size());
  for (std::size_t k = 0; k < sm.streams[0].size(); ++k)
    EXPECT_NEAR(sm.streams[0][k], ref.streams[0][k], 1e-9) << k;
}

namespace {

// Rolls the single-stream chain out from (label position i, run r) until the segment ends;
// returns (remaining k, next label position or L for end), or k = -1 on a dead end.
std::pair<int, int> rollout(const tables& t, std::mt19937_64& rng, int i, int r) {
  const auto& st = t.streams[0];
  const std::size_t L = st.labels.size();
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0;; ++k) {
    const int label = st.labels[static_cast<std::size_t>(i)];
    const double h = bf_hazard(t, label, r + k);
    std::vector<double> w{1 - h};
    for (std::size_t n = 0; n <= L; ++n) {
      double x = h * st.transition(static_cast<std::size_t>(i), n);
      if (n < L) x *= t.plausibility(label, st.labels[n], 1);
      w.push_back(x);
    }
    double W = 0;
    for (double x : w) W += x;
    if (!(W > 0)) return {-1, 0};
    double v = u(rng) * W;
    std::size_t e = 0;
    for (; e + 1 < w.size(); ++e) {
      if (v < w[e]) break;
      v -= w[e];
    }
    while (!(w[e] > 0)) --e;
    if (e > 0) return {k, static_cast<int>(e - 1)};
  }
}

}  // namespace

TEST(FilterPrediction, MatchesMonteCarloRolloutsFromTheFilteredState) {
  std::mt19937_64 rng(73);
  stream_spec sp;
  sp.labels = 3;
  sp.min_hi = 2;
  sp.extra = 4;
  sp.end_weight = 0.1;
  auto t = random_tables(rng, {sp});
  add_soft(t, t.streams[0].labels[0], t.streams[0].labels[2], bit(1), 0.85);
  auto ev = random_evidence(rng, t, 8, 1.5);
  // An ended stream scores log-likelihood 0: lift the labels' scores so the stream stays active.
  for (auto& row : ev)
    for (double& x : row) x += 3.5;
  const auto bf = brute_force(t, ev, true);
  filter f(t);
  for (const auto& row : ev) f.step(row);
  const auto pr = predict(f, 20);
  ASSERT_EQ(pr.streams.size(), 1u);
  // The filtered joint over (label, run) from the brute-force paths: sample, then roll out.
  std::vector<double> w;
  for (const auto& p : bf.paths) w.push_back(p.second);
  std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
  const int N = 40000;
  std::map<int, double> rem;
  std::vector<double> next(4, 0.0);
  int active = 0;
  for (int n = 0; n < N; ++n) {
    const auto& segs = bf.paths[pick(rng)].first;
    const auto& last = segs.back();
    if (last.end < static_cast<std::int64_t>(ev.size())) continue;  // the stream has ended
    const auto& L = t.streams[0].labels;
    const int i = static_cast<int>(std::find(L.begin(), L.end(), last.label) - L.begin());
    const auto [k, nx] = rollout(t, rng, i, static_cast<int>(ev.size() - last.start));
    if (k < 0) continue;
    ++active;
    rem[k] += 1;
    next[static_cast<std::size_t>(nx)] += 1;
  }
  ASSERT_GT(active, N / 2) << bf.paths.size() << " paths";
  for (std::size_t k = 0; k < pr.streams[0].remaining.size(); ++k) {
    const double p = pr.streams[0].remaining[k];
    const double mc = rem.count(static_cast<int>(k)) ? rem[static_cast<int>(k)] / active : 0.0;
    const double se = std::sqrt(std::max(p * (1 - p), 1.0 / active) / active);
    EXPECT_NEAR(mc, p, 4 * se) << "k " << k;
  }
  for (std::size_t n = 0; n < 4; ++n) {
    const double p = pr.streams[0].next_label[n];
    const double se = std::sqrt(std::max(p * (1 - p), 1.0 / active) / active);
    EXPECT_NEAR(next[n] / active, p, 4 * se) << "n " << n;
  }
  EXPECT_FALSE(pr.intervals.empty())
      << f.label_posterior(0)[0] << " " << f.label_posterior(0)[1] << " " << f.label_posterior(0)[2]
      << " ended " << f.stream_ended_probability(0);
  for (const auto& iv : pr.intervals) {
    EXPECT_GE(iv.start, 8);
    EXPECT_LE(iv.end, 8 + 20);
    EXPECT_LT(iv.start, iv.end);
  }
}

TEST(FilterComposites, SingleSlotBeliefAndStartEqualTheBruteForcePosterior) {
  std::mt19937_64 rng(74);
  stream_spec sp;
  sp.labels = 3;
  sp.min_hi = 2;
  sp.extra = 4;
  auto t = random_tables(rng, {sp});
  // Level 1: composite `busy` with one slot over labels 0 and 1, hull within [3, 5] samples.
  level_table l1;
  l1.index = 1;
  l1.name = "level1";
  label_table cl;
  cl.name = "busy";
  cl.level = 1;
  cl.composite = 0;
  cl.duration.min = 3;
  cl.duration.max = 5;
  cl.duration.pmf = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  derive_duration(cl.duration);
  l1.labels.push_back(static_cast<int>(t.labels.size()));
  composite_table c;
  c.name = "busy";
  c.level = 1;
  c.label = static_cast<int>(t.labels.size());
  c.slots.push_back({"x", {t.streams[0].labels[0], t.streams[0].labels[1]}});
  c.relations = {equals_mask};
  c.duration_min = 3;
  c.duration_max = 5;
  t.labels.push_back(cl);
  t.levels.push_back(l1);
  t.composites.push_back(c);
  const std::size_t n = t.labels.size();
  std::vector<relation_mask> masks(n * n, all_relations);
  for (std::size_t a = 0; a + 1 < n; ++a)
    for (std::size_t b = 0; b + 1 < n; ++b) masks[a * n + b] = t.admissible.masks[a * (n - 1) + b];
  t.admissible.masks = masks;
  auto ev = random_evidence(rng, t, 9, 1.0);
  const auto bf = brute_force(t, ev, true);
  filter f(t);
  for (const auto& row : ev) f.step(row);
  const double belief = f.composite_active(1)[0];
  EXPECT_EQ(f.composite_active_error(1)[0], 0.0);
  // Exactly, over every path of the brute-force posterior: the probability that sample T - 1 lies
  // in the hull of an instance the search finds, and the most probable start of that instance.
  const std::int64_t now = static_cast<std::int64_t>(ev.size()) - 1;
  EXPECT_NEAR(belief, bf_in_instance(t, bf, 0, now), 1e-9);
  std::map<std::int64_t, double> starts;  // start -> posterior weight of the instance holding T - 1
  for (const auto& [segs, w] : bf.paths) {
    sample_result r;
    for (const auto& sg : segs)
      r.intervals.push_back({sg.label, 0, sg.stream, sg.start, sg.end, {}});
    find_composite_instances(t, r, 20000);
    for (const auto& x : r.intervals)
      if (x.level == 1 && x.start <= now && now < x.end) {
        starts[x.start] += w;
        break;
      }
  }
  EXPECT_GT(belief, 0.01);       // the case is not trivial
  ASSERT_GE(starts.size(), 2u);  // nor is its start
  const auto best = std::max_element(starts.begin(), starts.end(),
                                     [](auto& a, auto& b) { return a.second < b.second; });
  EXPECT_EQ(f.composite_start(0), best->first);
}

TEST(FilterComposites, MultiSlotBeliefsByBackwardSamplingMatchThePosterior) {
  std::mt19937_64 rng(75);
  for (int variant = 0; variant < 2; ++variant) {
    stream_spec sp;
    sp.labels = variant == 0 ? 3 : 2;
    sp.min_hi = 2;
    sp.extra = 2;
    std::vector<stream_spec> specs{sp};
    if (variant == 1) specs.push_back(sp);
    auto t = random_tables(rng, specs);
    const relation_mask eq = equals_mask;
    if (variant == 0) {
      // Same-stream chain: x meets y.
      add_composite(t, "pair", {{t.streams[0].labels[0]}, {t.streams[0].labels[1]}},
                    {eq, bit(1), bit(8), eq}, 2, 9);
    } else {
      // Across streams: stream 1's first label during (or equal to / starting) stream 0's first.
      const relation_mask inside = static_cast<relation_mask>(bit(11) | bit(6) | bit(10) | bit(12));
      add_composite(t, "cover", {{t.streams[0].labels[0]}, {t.streams[1].labels[0]}},
                    {eq, inside, converse_mask(inside), eq}, 1, 9);
    }
    auto ev = random_evidence(rng, t, variant == 0 ? 8 : 7, 1.0);
    const auto bf = brute_force(t, ev, true);
    filter_options o;
    o.composite_samples = 4000;
    o.seed = 5;
    filter f(t, o);
    ASSERT_EQ(f.mode(), filter_mode::exact);
    for (const auto& row : ev) f.step(row);
    const double p = f.composite_active(1)[0];
    const double se = f.composite_active_error(1)[0];
    const double ref = bf_in_instance(t, bf, 0, static_cast<std::int64_t>(ev.size()) - 1);
    SCOPED_TRACE(variant);
    EXPECT_NEAR(p, ref, 4 * std::max(se, 1.0 / o.composite_samples));
    EXPECT_GT(ref, 0.0);  // the case is not trivial
    EXPECT_GT(se, 0.0);
  }
}

TEST(FilterPrediction, TwoStreamsExactMatchesJointRollouts) {
  std::mt19937_64 rng(76);
  stream_spec sp;
  sp.labels = 2;
  sp.min_hi = 2;
  sp.extra = 3;
  auto t = random_tables(rng, {sp, sp});
  const int a0 = t.streams[0].labels[0], b0 = t.streams[1].labels[0];
  const int a1 = t.streams[0].labels[1], b1 = t.streams[1].labels[1];
  // Cross-stream rules that act on the future: a0 may not overlap b0, a1 should contain b1.
  add_hard(t, a0, b0, static_cast<relation_mask>(all_relations & ~(bit(2) | bit(9))));
  add_soft(t, a1, b1, bit(11), 0.9);
  auto ev = random_evidence(rng, t, 6, 1.0);
  const auto bf = brute_force(t, ev, true);
  filter f(t);
  ASSERT_EQ(f.mode(), filter_mode::exact);
  for (const auto& row : ev) f.step(row);
  const auto pr = predict(f, 10);
  std::vector<double> w;
  for (const auto& p : bf.paths) w.push_back(p.second);
  std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
  const std::int64_t T = static_cast<std::int64_t>(ev.size());
  const int N = 30000;
  // P(end now) exactly: over the posterior paths, the probability that the next event ends the
  // stream's current segment.
  for (int s = 0; s < 2; ++s) {
    double ends = 0, total = 0;
    for (const auto& [segs, wt] : bf.paths) {
      std::vector<std::pair<int, std::int64_t>> open(2, {-1, 0});
      for (const auto& sg : segs)
        if (sg.end == T) open[static_cast<std::size_t>(sg.stream)] = {sg.label, sg.start};
      total += wt;
      if (open[static_cast<std::size_t>(s)].first < 0) continue;
      const auto events = bf_events(t, open, T);
      double W = 0, e = 0;
      for (const auto& ev2 : events) {
        W += ev2.second;
        if (ev2.first[static_cast<std::size_t>(s)] != -2) e += ev2.second;
      }
      if (W > 0) ends += wt * e / W;
    }
    EXPECT_NEAR(f.end_now_probability(s), ends / total, 1e-9) << s;
  }
  for (int s = 0; s < 2; ++s) {
    std::map<int, double> rem;
    std::vector<double> next(3, 0.0);
    int active = 0;
    std::uniform_real_distribution<double> u(0, 1);
    for (int n = 0; n < N; ++n) {
      const auto& segs = bf.paths[pick(rng)].first;
      std::vector<std::pair<int, std::int64_t>> open(2, {-1, 0});
      for (const auto& sg : segs)
        if (sg.end == T) open[static_cast<std::size_t>(sg.stream)] = {sg.label, sg.start};
      if (open[static_cast<std::size_t>(s)].first < 0) continue;
      // Roll the joint chain out until stream s's segment ends; a dead end rejects the draw.
      bool dead = false;
      for (std::int64_t now = T;; ++now) {
        const auto events = bf_events(t, open, now);
        double W = 0;
        for (const auto& e : events) W += e.second;
        if (!(W > 0)) {
          dead = true;
          break;
        }
        double v = u(rng) * W;
        std::size_t k = 0;
        for (; k + 1 < events.size() && v >= events[k].second; ++k) v -= events[k].second;
        const auto& e = events[k].first;
        if (e[static_cast<std::size_t>(s)] != -2) {
          ++active;
          rem[static_cast<int>(now - T)] += 1;
          const int nx = e[static_cast<std::size_t>(s)];
          next[nx < 0 ? 2 : static_cast<std::size_t>(nx)] += 1;
          break;
        }
        for (std::size_t q = 0; q < 2; ++q) {
          if (e[q] == -1) open[q] = {-1, 0};
          if (e[q] >= 0) open[q] = {t.streams[q].labels[static_cast<std::size_t>(e[q])], now};
        }
      }
      (void)dead;
    }
    ASSERT_GT(active, 1000);
    const auto& sp2 = pr.streams[static_cast<std::size_t>(s)];
    for (std::size_t k = 0; k < sp2.remaining.size(); ++k) {
      const double p = sp2.remaining[k];
      const double mc = rem.count(static_cast<int>(k)) ? rem[static_cast<int>(k)] / active : 0.0;
      EXPECT_NEAR(mc, p, 4 * std::sqrt(std::max(p * (1 - p), 1.0 / active) / active))
          << s << " k " << k;
    }
    for (std::size_t n = 0; n < 3; ++n) {
      const double p = sp2.next_label[n];
      EXPECT_NEAR(next[n] / active, p, 4 * std::sqrt(std::max(p * (1 - p), 1.0 / active) / active))
          << s << " n " << n;
    }
  }
}
