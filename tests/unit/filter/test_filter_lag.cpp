// Fixed-lag recognition against independent references: after each sample t the filter's
// P(label at t - k | X_0:t) equals the posterior of every segmentation of samples 0 .. t (one
// stream; two streams in exact mode with hard and soft cross-stream rules; factorised where it
// is exact), and the exact product Viterbi advanced with every step equals its rerun.
#include <gtest/gtest.h>

#include <limits>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;

namespace {

// P(stream s has label position i at sample u | X_0:T-1) (i = labels: ended) over the weighted
// complete paths of the brute force.
std::vector<double> bf_label_posterior(const tables& t, const brute_force_result& bf, int s,
                                       std::int64_t u) {
  const auto& labels = t.streams[static_cast<std::size_t>(s)].labels;
  std::vector<double> p(labels.size() + 1, 0.0);
  double total = 0;
  for (const auto& [segs, w] : bf.paths) {
    total += w;
    std::size_t at = labels.size();
    for (const auto& sg : segs)
      if (sg.stream == s && sg.start <= u && u < sg.end)
        at = static_cast<std::size_t>(std::find(labels.begin(), labels.end(), sg.label) -
                                      labels.begin());
    p[at] += w;
  }
  for (double& x : p) x /= total;
  return p;
}

// Steps the filter through ev with lag k and compares every fixed-lag posterior with the brute
// force over the prefix; returns how many (sample, stream) pairs were compared.
int expect_lag_posteriors(const tables& t, const std::vector<std::vector<double>>& ev, int lag,
                          filter_mode mode, filter_mode expected) {
  filter_options o;
  o.mode = mode;
  o.lag = lag;
  filter f(t, o);
  EXPECT_EQ(f.mode(), expected);
  const int S = static_cast<int>(t.streams.size());
  int compared = 0;
  for (std::size_t k = 0; k < ev.size(); ++k) {
    f.step(ev[k]);
    const std::int64_t at = static_cast<std::int64_t>(k) - lag;
    if (at < 0) {
      for (int s = 0; s < S; ++s) EXPECT_TRUE(f.fixed_lag_posterior(s).empty());
      continue;
    }
    const std::vector<std::vector<double>> prefix(ev.begin(),
                                                  ev.begin() + static_cast<std::ptrdiff_t>(k + 1));
    const auto bf = brute_force(t, prefix, true);
    for (int s = 0; s < S; ++s) {
      const auto want = bf_label_posterior(t, bf, s, at);
      const auto got = f.fixed_lag_posterior(s);
      SCOPED_TRACE(testing::Message() << "lag " << lag << " t " << k << " stream " << s);
      EXPECT_EQ(got.size(), want.size());
      if (got.size() != want.size()) continue;
      for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-9);
      ++compared;
    }
  }
  return compared;
}

}  // namespace

TEST(FilterFixedLagSmoothing, OneStreamWithSameStreamRulesEqualsTheBruteForcePosterior) {
  std::mt19937_64 rng(401);
  for (int trial = 0; trial < 3; ++trial) {
    const stream_spec sp{
        .labels = 3, .min_hi = 2, .extra = 2, .end_weight = trial == 1 ? 0.0 : 0.15};
    auto t = random_tables(rng, {sp});
    // A soft rule (label 0 should meet label 1, 0.8) and a hard one (label 2 never meets 0).
    add_soft(t, t.streams[0].labels[0], t.streams[0].labels[1], bit(1), 0.8);
    if (trial != 2)
      add_hard(t, t.streams[0].labels[2], t.streams[0].labels[0],
               static_cast<relation_mask>(all_relations & ~bit(1)));
    auto ev = random_evidence(rng, t, 9, 1.5);
    for (auto& row : ev)
      for (double& x : row) x += 2.5;  // labels about as likely as `ended`
    for (int lag : {1, 3, 8}) {
      SCOPED_TRACE(testing::Message() << "trial " << trial);
      EXPECT_EQ(expect_lag_posteriors(t, ev, lag, filter_mode::automatic, filter_mode::exact),
                9 - lag);
      // Forced factorised on one stream runs the same chain: exact too.
      EXPECT_EQ(expect_lag_posteriors(t, ev, lag, filter_mode::factorised, filter_mode::factorised),
                9 - lag);
    }
  }
}

TEST(FilterFixedLagSmoothing, TwoStreamsExactWithHardAndSoftCrossStreamRules) {
  std::mt19937_64 rng(402);
  for (int variant = 0; variant < 2; ++variant) {
    const stream_spec a{
        .labels = 2, .min_hi = 2, .extra = 2, .end_weight = variant == 1 ? 0.2 : 0.0};
    const stream_spec b{.labels = 2, .min_hi = 2, .extra = 2};
    auto t = random_tables(rng, {a, b});
    add_cross_stream_rules(t);
    auto ev = random_evidence(rng, t, 7, 1.5);
    SCOPED_TRACE(testing::Message() << "variant " << variant);
    for (int lag : {1, 2, 5})
      EXPECT_EQ(expect_lag_posteriors(t, ev, lag, filter_mode::exact, filter_mode::exact),
                2 * (7 - lag));
  }
}

TEST(FilterFixedLagSmoothing, FactorisedIndependentStreamsEqualTheBruteForcePosterior) {
  // Without cross-stream rules the streams are independent and each stream's own chain is the
  // model: factorised mode is exact.
  std::mt19937_64 rng(403);
  const stream_spec a{.labels = 2, .min_hi = 2, .extra = 1};
  const stream_spec b{.labels = 3, .min_hi = 2, .extra = 1, .end_weight = 0.2};
  const auto t = random_tables(rng, {a, b});
  const auto ev = random_evidence(rng, t, 7, 1.5);
  EXPECT_EQ(expect_lag_posteriors(t, ev, 3, filter_mode::factorised, filter_mode::factorised),
            2 * 4);
}

TEST(FilterFixedLagSmoothing, TheBackwardIsCutWhereTheForwardRestarted) {
  // A contradiction at sample 4 (every label impossible, and the stream cannot end): the filter
  // restarts there, so the posterior at u < 4 given samples up to t >= 4 is the one given
  // samples up to 3 (the brute force over the prefix before the cut).
  std::mt19937_64 rng(404);
  const stream_spec sp{.labels = 2, .min_hi = 2, .extra = 2};
  const auto t = random_tables(rng, {sp});
  auto ev = random_evidence(rng, t, 8, 1.5);
  for (double& x : ev[4]) x = -std::numeric_limits<double>::infinity();
  for (filter_mode mode : {filter_mode::automatic, filter_mode::exact}) {
    filter_options o;
    o.mode = mode;
    o.lag = 2;
    filter f(t, o);
    const std::vector<std::vector<double>> before(ev.begin(), ev.begin() + 4);
    const auto bf = brute_force(t, before, true);
    int checked = 0;
    for (std::size_t k = 0; k < ev.size(); ++k) {
      f.step(ev[k]);
      const std::int64_t at = static_cast<std::int64_t>(k) - 2;
      if (at < 2 || at >= 4 || k < 4) continue;
      const auto want = bf_label_posterior(t, bf, 0, at);
      const auto got = f.fixed_lag_posterior(0);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-9);
      ++checked;
    }
    EXPECT_EQ(f.contradictions().size(), 1u);
    EXPECT_EQ(checked, 2);  // targets 2 and 3, seen from samples 4 and 5
  }
}

TEST(FilterFixedLag, ExactProductViterbiAdvancedWithEveryStepEqualsTheRerunOfEachPrefix) {
  // Two streams in exact mode with hard and soft cross-stream rules and a contradiction at
  // sample 9 on stream 1: after every sample the on-line labels equal the product Viterbi rerun
  // over the prefix (map_segmentation of a filter that saw the same samples).
  std::mt19937_64 rng(405);
  const stream_spec sp{.labels = 2, .min_hi = 2, .extra = 2};
  auto t = random_tables(rng, {sp, sp});
  add_cross_stream_rules(t, false);
  auto ev = random_evidence(rng, t, 24, 2.0);
  for (int l : t.streams[1].labels)
    ev[9][static_cast<std::size_t>(l)] = -std::numeric_limits<double>::infinity();
  for (int lag : {1, 4}) {
    filter_options o;
    o.mode = filter_mode::exact;
    o.lag = lag;
    filter f(t, o);
    ASSERT_EQ(f.mode(), filter_mode::exact);
    EXPECT_TRUE(f.fixed_lag_online());
    filter_options off = o;
    off.lag = 0;
    int checked = 0;
    for (std::size_t k = 0; k < ev.size(); ++k) {
      f.step(ev[k]);
      const auto got = fixed_lag_labels(f);
      const std::int64_t at = static_cast<std::int64_t>(k) - lag;
      if (at < 0) continue;
      filter g(t, off);
      for (std::size_t u = 0; u <= k; ++u) g.step(ev[u]);
      EXPECT_FALSE(g.fixed_lag_online());
      for (int s = 0; s < 2; ++s) {
        int want = -1;
        for (const auto& r : map_segmentation(g, false))
          if (r.level == 0 && r.stream == s && r.start <= at && at < r.end) want = r.label;
        SCOPED_TRACE(testing::Message() << "lag " << lag << " t " << k << " stream " << s);
        EXPECT_EQ(got[static_cast<std::size_t>(s)], want);
        ++checked;
      }
    }
    EXPECT_EQ(f.contradictions().size(), 1u);
    EXPECT_EQ(checked, 2 * (24 - lag));
  }
}
