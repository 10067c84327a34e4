// Synthetic evidence: the noise model's exact values without noise, its normal draws, and
// recognition by per-sample argmax degrading as the margin falls.
#include <gtest/gtest.h>

#include <cmath>

#include "maherp/runtime/evidence.hpp"
#include "small_tables.hpp"

namespace rt = maherp::runtime;
using namespace maherp::filterio_test;

namespace {

rt::tables three_labels() {
  // hand: a, b, c (2 to 4 samples); eye: x, y; hand may end.
  return make_tables({"hand", "eye"},
                     {{"a", 0, 2, {0.3, 0.4, 0.3}},
                      {"b", 0, 2, {0.3, 0.4, 0.3}},
                      {"c", 0, 2, {0.3, 0.4, 0.3}},
                      {"x", 1, 1, {0.5, 0.5}},
                      {"y", 1, 1, {0.5, 0.5}}},
                     {{1 / 3.0, 1 / 3.0, 1 / 3.0}, {0.5, 0.5}},
                     {{0.1, 0.45, 0.4, 0.05, 0.45, 0.1, 0.4, 0.05, 0.4, 0.45, 0.1, 0.05},
                      {0.5, 0.5, 0.0, 0.5, 0.5, 0.0}});
}

// The truth's level-0 label of stream s at sample t, -1 when none.
int truth_at(const rt::sample_result& r, int s, std::int64_t t) {
  for (const auto& x : r.intervals)
    if (x.level == 0 && x.stream == s && x.start <= t && t < x.end) return x.label;
  return -1;
}

}  // namespace

TEST(synthetic_evidence, noise_free_values_are_the_margin) {
  const auto t = three_labels();
  rt::sample_result truth;
  truth.intervals = {{0, 0, 0, 0, 3, {}}, {1, 0, 0, 3, 5, {}}, {3, 0, 1, 0, 6, {}}};
  auto e = rt::synthetic_evidence(t, truth, 6, {2.5, 0.0}, 7);
  ASSERT_EQ(e.samples(), 6);
  // Sample 1: hand is a (true a: 0 - (-2.5) = 2.5; b, c: -2.5 + 2.5 = 0); eye is x.
  EXPECT_EQ(std::vector<double>(e.row(1).begin(), e.row(1).end()),
            (std::vector<double>{2.5, 0, 0, 2.5, 0}));
  EXPECT_EQ(e.row(4)[1], 2.5);
  // Sample 5: hand has ended: every label -2.5 below `end`.
  EXPECT_EQ(e.row(5)[0], -2.5);
  EXPECT_EQ(e.row(5)[2], -2.5);
  EXPECT_EQ(e.row(5)[3], 2.5);
}

TEST(synthetic_evidence, standard_normal_moments) {
  rt::random_source rng(3);
  const int n = 200000;
  double sum = 0, sq = 0, four = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rt::standard_normal(rng);
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sq += z * z;
    four += z * z * z * z;
  }
  // Standard errors: mean 1/sqrt(n), variance sqrt(2/n), fourth moment sqrt(96/n).
  EXPECT_NEAR(sum / n, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(sq / n, 1.0, 4 * std::sqrt(2.0 / n));
  EXPECT_NEAR(four / n, 3.0, 4 * std::sqrt(96.0 / n));
}

TEST(synthetic_evidence, argmax_accuracy_rises_as_the_margin_grows) {
  const auto t = three_labels();
  rt::sample_options o;
  o.seed = 5;
  o.duration = 4000;
  auto truth = rt::sample_timeline(t, o);
  ASSERT_TRUE(truth.failure.empty());
  std::vector<double> accuracy;
  for (double margin : {0.0, 0.5, 1.0, 2.0, 4.0}) {
    auto e = rt::synthetic_evidence(t, truth, o.duration, {margin, 1.0}, 11);
    double right = 0, total = 0;
    for (std::int64_t s = 0; s < o.duration; ++s) {
      const int want = truth_at(truth, 1, s);  // the eye stream never ends
      ASSERT_GE(want, 0);
      const int got = e.row(s)[3] >= e.row(s)[4] ? 3 : 4;
      right += got == want;
      total += 1;
    }
    accuracy.push_back(right / total);
  }
  // Two labels: chance at margin 0; P(Z1 - Z2 < margin) = Phi(margin / sqrt 2) otherwise.
  const double se = 4 * std::sqrt(0.25 / 4000);
  EXPECT_NEAR(accuracy[0], 0.5, se);
  EXPECT_NEAR(accuracy[2], 0.5 * std::erfc(-1.0 / 2.0), se);
  EXPECT_NEAR(accuracy[4], 0.5 * std::erfc(-4.0 / 2.0), se);
  for (std::size_t k = 1; k < accuracy.size(); ++k) EXPECT_GT(accuracy[k], accuracy[k - 1]);
}

TEST(synthetic_evidence, same_seed_same_values) {
  const auto t = three_labels();
  rt::sample_options o;
  o.seed = 2;
  o.duration = 50;
  auto truth = rt::sample_timeline(t, o);
  auto a = rt::synthetic_evidence(t, truth, 50, {}, 1), b = rt::synthetic_evidence(t, truth, 50, {}, 1);
  auto c = rt::synthetic_evidence(t, truth, 50, {}, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(rt::write_evidence(t, a), rt::write_evidence(t, b));
}

TEST(synthetic_evidence, parses_the_noise_spec) {
  auto n = rt::parse_evidence_noise("margin=3,sd=0.5");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->margin, 3.0);
  EXPECT_EQ(n->sd, 0.5);
  n = rt::parse_evidence_noise("sd=2");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->margin, 2.0);
  EXPECT_EQ(n->sd, 2.0);
  for (const char* bad : {"margin=-1", "sd=nan", "noise=2", "margin", "margin=2,margin=3",
                          "sd=1e999", "margin=2;sd=1"}) {
    const auto r = rt::parse_evidence_noise(bad);
    EXPECT_FALSE(r) << bad;
    EXPECT_FALSE(r.error().empty()) << bad;
  }
}
