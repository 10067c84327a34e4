// Exact mode against brute force over every joint segmentation of a few samples (one stream, two
// streams with hard and soft cross-stream rules); factorised mode's KL divergence from exact.
#include <gtest/gtest.h>

#include <cmath>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;

namespace {

// Two streams of two or three labels with short durations, and cross-stream rules: a hard rule
// (stream 0's first label never overlaps stream 1's first label; neither may start together)
// and soft ones (stream 0's second label should contain stream 1's second, 0.9; its first
// should meet stream 1's second label, 0.7).
tables two_stream_model(std::mt19937_64& rng, int variant) {
  stream_spec a, b;
  a.labels = 2 + variant % 2;
  b.labels = 2;
  a.min_lo = b.min_lo = 1;
  a.min_hi = b.min_hi = 2;
  a.extra = b.extra = 2;
  a.end_weight = variant == 2 ? 0.2 : 0.0;
  auto t = random_tables(rng, {a, b});
  add_cross_stream_rules(t);
  if (variant == 3)
    add_hard(t, t.streams[0].labels[1], t.streams[0].labels[0],
             static_cast<relation_mask>(all_relations & ~bit(1)));
  return t;
}

void expect_matches(const tables& t, const std::vector<std::vector<double>>& ev, filter_mode mode) {
  const auto bf = brute_force(t, ev);
  filter_options o;
  o.mode = mode;
  filter f(t, o);
  ASSERT_EQ(f.mode(), filter_mode::exact);
  for (std::size_t k = 0; k < ev.size(); ++k) {
    ASSERT_TRUE(f.step(ev[k]));
    for (std::size_t s = 0; s < t.streams.size(); ++s) {
      const auto lp = f.label_posterior(static_cast<int>(s));
      const auto& ref = bf.marginal[k][s];
      for (std::size_t i = 0; i < lp.size(); ++i)
        EXPECT_NEAR(lp[i], ref[i], 1e-9) << "t " << k << " s " << s;
      EXPECT_NEAR(f.stream_ended_probability(static_cast<int>(s)), ref.back(), 1e-9);
      const auto rl = f.run_length_posterior(static_cast<int>(s));
      for (std::size_t r = 0; r < rl.size(); ++r) EXPECT_NEAR(rl[r], bf.run[k][s][r], 1e-9);
    }
    EXPECT_NEAR(f.log_evidence(), bf.log_evidence[k], 1e-9) << "t " << k;
  }
}

}  // namespace

TEST(FilterBruteForce, SingleStreamExact) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 4; ++trial) {
    stream_spec sp;
    sp.labels = 3;
    sp.min_hi = 2;
    sp.extra = 3;
    sp.end_weight = trial == 1 ? 0.15 : 0.0;
    auto t = random_tables(rng, {sp});
    if (trial >= 2) {
      add_soft(t, t.streams[0].labels[0], t.streams[0].labels[1], bit(1), 0.9);
      add_hard(t, t.streams[0].labels[2], t.streams[0].labels[0],
               static_cast<relation_mask>(all_relations & ~bit(1)));
    }
    auto ev = random_evidence(rng, t, 9);
    SCOPED_TRACE(trial);
    expect_matches(t, ev, filter_mode::automatic);
    expect_matches(t, ev, filter_mode::exact);
  }
}

TEST(FilterBruteForce, TwoStreamsWithHardAndSoftRules) {
  std::mt19937_64 rng(33);
  for (int variant = 0; variant < 4; ++variant) {
    auto t = two_stream_model(rng, variant);
    auto ev = random_evidence(rng, t, 7, 1.5);
    SCOPED_TRACE(variant);
    expect_matches(t, ev, filter_mode::automatic);
  }
}

// KL(exact || factorised) of each stream's filtered marginal (labels and `ended`), averaged over
// samples and streams. The documented bound (docs/filter.md) is 0.05 nats on these models.
TEST(FilterBruteForce, FactorisedKullbackLeiblerFromExactIsBounded) {
  std::mt19937_64 rng(45);
  double worst = 0, sum = 0;
  int count = 0;
  for (int variant = 0; variant < 4; ++variant) {
    auto t = two_stream_model(rng, variant);
    auto ev = random_evidence(rng, t, 7, 1.5);
    filter_options ox, of;
    ox.mode = filter_mode::exact;
    of.mode = filter_mode::factorised;
    filter fx(t, ox), ff(t, of);
    ASSERT_EQ(ff.mode(), filter_mode::factorised);
    for (const auto& row : ev) {
      fx.step(row);
      ff.step(row);
      for (int s = 0; s < 2; ++s) {
        std::vector<double> p(fx.label_posterior(s).begin(), fx.label_posterior(s).end());
        std::vector<double> q(ff.label_posterior(s).begin(), ff.label_posterior(s).end());
        p.push_back(fx.stream_ended_probability(s));
        q.push_back(ff.stream_ended_probability(s));
        double kl = 0;
        for (std::size_t i = 0; i < p.size(); ++i)
          if (p[i] > 0) kl += p[i] * std::log(p[i] / std::max(q[i], 1e-300));
        worst = std::max(worst, kl);
        sum += kl;
        ++count;
      }
    }
  }
  const double mean = sum / count;
  RecordProperty("mean_kl", std::to_string(mean));
  RecordProperty("worst_kl", std::to_string(worst));
  std::printf("factorised vs exact: mean KL %.4g nats, worst %.4g nats over %d marginals\n", mean,
              worst, count);
  EXPECT_LT(mean, 0.05);
}
