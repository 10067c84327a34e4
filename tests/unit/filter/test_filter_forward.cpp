// The per-stream forward against a naive forward over the expanded state (label, run length),
// written plainly from the model: O(L^2 D) per step, every transition enumerated.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;

namespace {

// alpha over (label position, r) with r = 1..max, plus `ended`; normalised; log p(X_1:t).
struct naive_forward {
  const tables& t;
  const stream_table& st;
  std::map<std::pair<int, int>, double> alpha, z;
  double ended = 0, z_ended = 0;
  double log_joint = 0, log_z = 0;
  int steps = 0;

  naive_forward(const tables& tt) : t(tt), st(tt.streams[0]) {}

  double hazard(int i, int r) const {
    const auto& d =
        t.labels[static_cast<std::size_t>(st.labels[static_cast<std::size_t>(i)])].duration;
    if (r < d.min) return 0;
    if (r >= d.max) return 1;
    double surv = 0;
    for (int k = r; k <= d.max; ++k) surv += d.pmf[static_cast<std::size_t>(k - d.min)];
    return surv > 0 ? d.pmf[static_cast<std::size_t>(r - d.min)] / surv : 1;
  }

  // One transition of the locally normalised chain.
  void transition(std::map<std::pair<int, int>, double>& a, double& e) const {
    std::map<std::pair<int, int>, double> out;
    double out_e = e;
    const int L = static_cast<int>(st.labels.size());
    for (const auto& [key, mass] : a) {
      const auto [i, r] = key;
      const double h = hazard(i, r);
      std::vector<double> w;
      double W = 1 - h;
      for (int n = 0; n <= L; ++n) {
        double x = h * st.transition(static_cast<std::size_t>(i), static_cast<std::size_t>(n));
        if (n < L)
          x *= t.plausibility(st.labels[static_cast<std::size_t>(i)],
                              st.labels[static_cast<std::size_t>(n)], 1);
        w.push_back(x);
        W += x;
      }
      if (W <= 0) continue;  // dead end
      if (1 - h > 0) out[{i, r + 1}] += mass * (1 - h) / W;
      for (int n = 0; n < L; ++n)
        if (w[static_cast<std::size_t>(n)] > 0)
          out[{n, 1}] += mass * w[static_cast<std::size_t>(n)] / W;
      out_e += mass * w[static_cast<std::size_t>(L)] / W;
    }
    a = out;
    e = out_e;
  }

  void step(const std::vector<double>& ll) {
    if (steps == 0) {
      for (std::size_t i = 0; i < st.labels.size(); ++i) {
        alpha[{static_cast<int>(i), 1}] = st.initial[i];
        z[{static_cast<int>(i), 1}] = st.initial[i];
      }
    } else {
      transition(alpha, ended);
      transition(z, z_ended);
      double zs = z_ended;
      for (auto& [k, v] : z) zs += v;
      log_z += std::log(zs);
      for (auto& [k, v] : z) v /= zs;
      z_ended /= zs;
    }
    double total = ended;
    for (auto& [k, v] : alpha) {
      v *= std::exp(ll[static_cast<std::size_t>(st.labels[static_cast<std::size_t>(k.first)])]);
      total += v;
    }
    log_joint += std::log(total);
    for (auto& [k, v] : alpha) v /= total;
    ended /= total;
    ++steps;
  }
  double log_evidence() const { return log_joint - log_z; }
  std::vector<double> label_posterior() const {
    std::vector<double> p(st.labels.size(), 0.0);
    for (const auto& [k, v] : alpha) p[static_cast<std::size_t>(k.first)] += v;
    return p;
  }
  std::vector<double> run_posterior(int D) const {
    std::vector<double> p(static_cast<std::size_t>(D), 0.0);
    for (const auto& [k, v] : alpha) p[static_cast<std::size_t>(k.second - 1)] += v;
    return p;
  }
};

void compare(const tables& t, const std::vector<std::vector<double>>& ev, filter_mode mode,
             double tol = 1e-9) {
  filter_options o;
  o.mode = mode;
  filter f(t, o);
  naive_forward ref(t);
  for (const auto& row : ev) {
    ASSERT_TRUE(f.step(row));
    ref.step(row);
    const auto lp = f.label_posterior(0);
    const auto rp = ref.label_posterior();
    ASSERT_EQ(lp.size(), rp.size());
    for (std::size_t i = 0; i < lp.size(); ++i)
      EXPECT_NEAR(lp[i], rp[i], tol) << "t " << f.samples_seen();
    const auto rl = f.run_length_posterior(0);
    const auto rr = ref.run_posterior(static_cast<int>(rl.size()));
    for (std::size_t i = 0; i < rl.size(); ++i) EXPECT_NEAR(rl[i], rr[i], tol);
    EXPECT_NEAR(f.stream_ended_probability(0), ref.ended, tol);
    EXPECT_NEAR(f.log_evidence(), ref.log_evidence(),
                1e-9 * std::max(1.0, std::abs(ref.log_evidence())));
  }
}

}  // namespace

TEST(FilterForward, MatchesNaiveForwardOnRandomSingleStreamModels) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    stream_spec sp;
    sp.labels = 2 + trial % 4;
    sp.min_lo = 1;
    sp.min_hi = 4;
    sp.extra = 6 + trial;
    sp.end_weight = trial % 3 == 0 ? 0.1 : 0.0;
    auto t = random_tables(rng, {sp});
    auto ev = random_evidence(rng, t, 40);
    SCOPED_TRACE(trial);
    compare(t, ev, filter_mode::automatic);
  }
}

// Fixed durations (no hazard below the longest run: the kernels skip reading g there), alone and
// mixed with spread ones, long enough for the unrolled loops.
TEST(FilterForward, MatchesNaiveForwardWithFixedDurations) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 4; ++trial) {
    stream_spec sp;
    sp.labels = 3 + trial;
    sp.min_lo = 2;
    sp.min_hi = 21;
    sp.extra = 0;
    sp.end_weight = trial % 2 == 0 ? 0.1 : 0.0;
    auto t = random_tables(rng, {sp});
    if (trial >= 2) {
      auto& d = t.labels[static_cast<std::size_t>(t.streams[0].labels[0])].duration;
      d.min = 3;
      d.max = 19;
      d.pmf = random_simplex(rng, 17);
      derive_duration(d);
    }
    auto ev = random_evidence(rng, t, 70, 1.0);
    for (auto& row : ev)
      for (double& x : row) x += 3;
    SCOPED_TRACE(trial);
    compare(t, ev, filter_mode::automatic);
  }
}

TEST(FilterForward, SoftAndHardSameStreamRulesAndDeadEnds) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 8; ++trial) {
    stream_spec sp;
    sp.labels = 3;
    sp.extra = 5;
    auto t = random_tables(rng, {sp});
    // Label 0 may not meet label 1; label 1 should (0.8) meet label 2; label 2 may meet nothing:
    // a segment of label 2 at its maximum duration is a dead end.
    add_hard(t, 0, 1, static_cast<relation_mask>(all_relations & ~bit(1)));
    add_soft(t, 1, 2, bit(1), 0.8);
    if (trial % 2 == 0)
      for (int b = 0; b < 3; ++b)
        add_hard(t, 2, b, static_cast<relation_mask>(all_relations & ~bit(1)));
    auto ev = random_evidence(rng, t, 30);
    SCOPED_TRACE(trial);
    compare(t, ev, filter_mode::automatic);
  }
}

TEST(FilterForward, ExactAndFactorisedCoincideOnOneStream) {
  std::mt19937_64 rng(3);
  stream_spec sp;
  sp.labels = 4;
  sp.extra = 7;
  sp.end_weight = 0.05;
  auto t = random_tables(rng, {sp});
  add_soft(t, 0, 1, bit(1), 0.3);
  auto ev = random_evidence(rng, t, 30);
  filter_options ox, of;
  ox.mode = filter_mode::exact;
  of.mode = filter_mode::factorised;
  filter fx(t, ox), ff(t, of);
  EXPECT_EQ(fx.mode(), filter_mode::exact);
  EXPECT_EQ(ff.mode(), filter_mode::factorised);
  for (const auto& row : ev) {
    fx.step(row);
    ff.step(row);
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_NEAR(fx.label_posterior(0)[i], ff.label_posterior(0)[i], 1e-12);
    EXPECT_NEAR(fx.log_evidence(), ff.log_evidence(), 1e-9);
    EXPECT_NEAR(fx.end_now_probability(0), ff.end_now_probability(0), 1e-12);
  }
  // And both against the naive forward.
  compare(t, ev, filter_mode::exact);
}

TEST(FilterForward, ContradictingEvidenceRestartsWithoutNaN) {
  std::mt19937_64 rng(5);
  stream_spec sp;
  sp.labels = 3;
  for (filter_mode mode : {filter_mode::automatic, filter_mode::exact, filter_mode::factorised}) {
    auto t = random_tables(rng, {sp, sp});
    filter_options o;
    o.mode = mode;
    filter f(t, o);
    auto ev = random_evidence(rng, t, 12);
    for (auto& x : ev[5]) x = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < ev.size(); ++k) {
      const bool ok = f.step(ev[k]);
      EXPECT_EQ(ok, k != 5) << k;
      for (int s = 0; s < 2; ++s) {
        double sum = f.stream_ended_probability(s);
        for (double p : f.label_posterior(s)) {
          EXPECT_FALSE(std::isnan(p));
          sum += p;
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
      }
      EXPECT_FALSE(std::isnan(f.log_evidence()));
      // After the restart at sample 5 every stream is in its first sample of a new segment: all
      // of its mass is at run length 1 (one sample later at 1 or 2), and since the evidence at 5
      // has no mass under any state it is ignored, so the labels are the initial distribution.
      if (k == 5 || k == 6) {
        for (int s = 0; s < 2; ++s) {
          SCOPED_TRACE(testing::Message() << "sample " << k << " stream " << s);
          EXPECT_EQ(f.stream_ended_probability(s), 0.0);  // these streams never end
          const auto rl = f.run_length_posterior(s);
          double young = 0;
          for (std::size_t r = 0; r < rl.size() && r < k - 4; ++r) young += rl[r];
          EXPECT_NEAR(young, 1.0, 1e-12);
          if (k == 5) {
            const auto lp = f.label_posterior(s);
            const auto& initial = t.streams[static_cast<std::size_t>(s)].initial;
            ASSERT_EQ(lp.size(), initial.size());
            for (std::size_t i = 0; i < lp.size(); ++i) EXPECT_NEAR(lp[i], initial[i], 1e-12);
          }
        }
      }
    }
    ASSERT_EQ(f.contradictions().size(), 1u);
    EXPECT_EQ(f.contradictions()[0], 5);
  }
}

TEST(FilterForward, ImpossibleLabelGetsNoMass) {
  std::mt19937_64 rng(9);
  stream_spec sp;
  sp.labels = 3;
  auto t = random_tables(rng, {sp});
  filter f(t);
  auto ev = random_evidence(rng, t, 10);
  for (auto& row : ev) row[1] = -std::numeric_limits<double>::infinity();
  for (const auto& row : ev) {
    EXPECT_TRUE(f.step(row));
    EXPECT_EQ(f.label_posterior(0)[1], 0.0);
  }
}

namespace {
struct vector_source : maherp::runtime::evidence_source {
  const std::vector<std::vector<double>>& rows;
  explicit vector_source(const std::vector<std::vector<double>>& r) : rows(r) {}
  bool evidence_at(std::int64_t t, std::span<double> out) override {
    if (t < 0 || t >= static_cast<std::int64_t>(rows.size())) return false;
    std::copy(rows[static_cast<std::size_t>(t)].begin(), rows[static_cast<std::size_t>(t)].end(),
              out.begin());
    return true;
  }
};
}  // namespace

TEST(FilterForward, EvidenceSourceStepsLikeRows) {
  std::mt19937_64 rng(13);
  stream_spec sp;
  sp.labels = 3;
  auto t = random_tables(rng, {sp, sp});
  const auto ev = random_evidence(rng, t, 15);
  filter a(t), b(t);
  vector_source src(ev);
  int n = 0;
  while (b.step(src)) ++n;
  EXPECT_EQ(n, 15);
  for (const auto& row : ev) a.step(row);
  EXPECT_EQ(b.samples_seen(), 15);
  EXPECT_DOUBLE_EQ(a.log_evidence(), b.log_evidence());
  for (int s = 0; s < 2; ++s)
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_DOUBLE_EQ(a.label_posterior(s)[i], b.label_posterior(s)[i]);
}

TEST(FilterForward, ModeChoiceAndFallback) {
  std::mt19937_64 rng(17);
  stream_spec sp;
  sp.labels = 3;
  sp.extra = 6;
  auto t = random_tables(rng, {sp, sp});
  filter_options o;
  o.exact_state_limit = 10;  // far below the product state count
  filter small(t, o);
  EXPECT_GT(small.product_state_count(), 10u);
  EXPECT_EQ(small.mode(), filter_mode::factorised);
  ASSERT_FALSE(small.notes().empty());
  EXPECT_NE(small.notes()[0].find("factorised"), std::string::npos);
  o.mode = filter_mode::exact;  // forced: runs exact although above the limit
  filter forced(t, o);
  EXPECT_EQ(forced.mode(), filter_mode::exact);
  filter automatic(t);
  EXPECT_EQ(automatic.mode(), filter_mode::exact);
  EXPECT_EQ(automatic.product_state_count(), forced.product_state_count());
  // Three streams of 2000-sample supports: about 2e11 product states. Forced exact falls back.
  stream_spec big;
  big.labels = 3;
  big.min_lo = 1000;
  big.min_hi = 1000;
  big.extra = 1000;
  auto huge = random_tables(rng, {big, big, big});
  filter_options fx;
  fx.mode = filter_mode::exact;
  fx.history = 10;
  filter fallback(huge, fx);
  EXPECT_EQ(fallback.mode(), filter_mode::factorised);
  ASSERT_FALSE(fallback.notes().empty());
  EXPECT_NE(fallback.notes()[0].find("memory"), std::string::npos);
  std::vector<double> row(huge.label_count(), -1.0);
  EXPECT_TRUE(fallback.step(row));
  EXPECT_NEAR(fallback.label_posterior(0)[0] + fallback.label_posterior(0)[1] +
                  fallback.label_posterior(0)[2],
              1.0, 1e-12);
}

TEST(FilterForward, WrongRowSizeIsRejectedAndNaNNeverEscapes) {
  std::mt19937_64 rng(19);
  stream_spec sp;
  sp.labels = 2;
  auto t = random_tables(rng, {sp});
  filter f(t);
  std::vector<double> short_row(1, 0.0);
  EXPECT_THROW(f.step(short_row), std::invalid_argument);
  std::vector<double> bad{std::nan(""), std::numeric_limits<double>::infinity()};
  EXPECT_FALSE(f.step(bad));
  for (double p : f.label_posterior(0)) EXPECT_FALSE(std::isnan(p));
  EXPECT_FALSE(std::isnan(f.log_evidence()));
  std::vector<double> good{-1.0, -2.0};
  EXPECT_TRUE(f.step(good));
  EXPECT_NEAR(f.label_posterior(0)[0] + f.label_posterior(0)[1], 1.0, 1e-12);
}
