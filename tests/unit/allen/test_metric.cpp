// Tests of the endpoint STP: translation of relations, durations, hull bounds, negative cycles.
#include "maherp/compiler/allen/metric.hpp"
#include "maherp/compiler/allen/subclasses.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "reference.hpp"

namespace maherp::compiler::allen {
namespace {

using enum basic;

network chain(std::initializer_list<basic> relations) {
  network net(static_cast<int>(relations.size()) + 1);
  int i = 0;
  for (basic b : relations) {
    net.set(i, i + 1, b);
    ++i;
  }
  return net;
}

TEST(Metric, BeforeLeavesAGapOfOneSample) {
  network net = chain({before, before});
  net.set(0, 2, before);
  metric_constraints m;
  m.durations = {{100, unbounded}, {100, unbounded}, {100, unbounded}};
  const auto r = solve_metric(net, m);
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.times[0], (interval_times{0, 100}));
  EXPECT_EQ(r.times[1], (interval_times{101, 201}));
  EXPECT_EQ(r.times[2], (interval_times{202, 302}));
  EXPECT_EQ(r.min_hull, 302);
  EXPECT_EQ(r.max_hull, unbounded);
}

TEST(Metric, MeetsSharesTheEndpoint) {
  network net = chain({meets});
  const auto r = solve_metric(net, {});
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.times[0].end, r.times[1].start);
  EXPECT_EQ(r.times[0], (interval_times{0, 1}));
}

TEST(Metric, HullUpperBoundGivesANegativeCycle) {
  network net = chain({meets, meets});
  net.set(0, 2, before);
  metric_constraints m;
  m.durations = {{100, unbounded}, {100, unbounded}, {100, unbounded}};
  m.hull = sample_range{1, 250};
  const auto r = solve_metric(net, m);
  ASSERT_FALSE(r.consistent);
  ASSERT_FALSE(r.negative_cycle.empty());
  std::int64_t sum = 0;
  bool has_hull = false;
  int durations = 0;
  for (std::size_t k = 0; k < r.negative_cycle.size(); ++k) {
    const auto& c = r.negative_cycle[k];
    sum += c.bound;
    EXPECT_EQ(c.to, r.negative_cycle[(k + 1) % r.negative_cycle.size()].from);
    has_hull |= c.origin.what == constraint_origin::kind::hull_upper;
    durations += c.origin.what == constraint_origin::kind::duration_lower;
  }
  EXPECT_LT(sum, 0);
  EXPECT_TRUE(has_hull);
  EXPECT_EQ(durations, 3);
  // Variables and constraints in words, as metric.hpp documents them.
  EXPECT_EQ(variable_name(2 * 1, 3), "s1");
  EXPECT_EQ(variable_name(2 * 2 + 1, 3), "e2");
  EXPECT_EQ(variable_name(2 * 3, 3), "hull_start");
  EXPECT_EQ(variable_name(2 * 3 + 1, 3), "hull_end");
  difference_constraint c;
  c.from = 2 * 1;   // s1
  c.to = 2 * 0 + 1; // e0: e0 - s1 <= -1 is `before` between 0 and 1
  c.bound = -1;
  c.origin = {constraint_origin::kind::relation, 0, 1};
  EXPECT_EQ(describe(c, 3), "e0 - s1 <= -1 (relation of 0 to 1)");
}

TEST(Metric, HullLowerBoundIsExact) {
  network net = chain({meets});
  metric_constraints m;
  m.durations = {{1, 3}, {1, 3}};
  m.hull = sample_range{7, unbounded};
  auto r = solve_metric(net, m);
  EXPECT_FALSE(r.consistent);
  EXPECT_TRUE(r.hull_too_short);
  EXPECT_EQ(r.longest_hull, 6);
  m.hull = sample_range{6, unbounded};
  r = solve_metric(net, m);
  ASSERT_TRUE(r.consistent);
  EXPECT_EQ(r.times[1].end - r.times[0].start, 6);
  EXPECT_EQ(r.min_hull, 6);
  EXPECT_EQ(r.max_hull, 6);
}

TEST(Metric, DurationUpperBelowLowerIsInconsistent) {
  network net(1);
  metric_constraints m;
  m.durations = {{5, 4}};
  EXPECT_FALSE(solve_metric(net, m).consistent);
}

// Brute force over integer times 0..T for atomic scenarios of three intervals.
TEST(Metric, AgreesWithBruteForceOnSmallScenarios) {
  std::mt19937 rng(8);
  constexpr int T = 14;
  int feasible = 0, infeasible = 0;
  for (int k = 0; k < 160; ++k) {
    // A random realisable scenario: relations read off random integer intervals.
    int s[3], e[3];
    for (int i = 0; i < 3; ++i) {
      s[i] = static_cast<int>(rng() % 6);
      e[i] = s[i] + 1 + static_cast<int>(rng() % 4);
    }
    network net(3);
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) net.set(i, j, relation_between(s[i], e[i], s[j], e[j]));
    metric_constraints m;
    for (int i = 0; i < 3; ++i) {
      const std::int64_t lo = 1 + rng() % 3;
      m.durations.push_back(
          {lo, rng() % 3 == 0 ? unbounded : lo + static_cast<std::int64_t>(rng() % 3)});
    }
    if (rng() % 2)
      m.hull = sample_range{static_cast<std::int64_t>(1 + rng() % 9),
                            static_cast<std::int64_t>(3 + rng() % 10)};
    // brute force: times in 0..T (the earliest start can be taken as 0; every feasible instance
    // here has a solution within T because durations and gaps needed are small)
    bool truth = false;
    for (int a0 = 0; a0 <= T && !truth; ++a0)
      for (int b0 = a0 + 1; b0 <= T && !truth; ++b0)
        for (int a1 = 0; a1 <= T && !truth; ++a1)
          for (int b1 = a1 + 1; b1 <= T && !truth; ++b1)
            for (int a2 = 0; a2 <= T && !truth; ++a2)
              for (int b2 = a2 + 1; b2 <= T && !truth; ++b2) {
                const int ss[3] = {a0, a1, a2}, ee[3] = {b0, b1, b2};
                bool ok = std::min({a0, a1, a2}) == 0;
                for (int i = 0; i < 3 && ok; ++i) {
                  const auto d = ee[i] - ss[i];
                  ok = d >= m.durations[i].lo && d <= m.durations[i].hi;
                  for (int j = i + 1; j < 3 && ok; ++j)
                    ok = reference::relation_of(ss[i], ee[i], ss[j], ee[j]) ==
                         static_cast<int>(net.at(i, j).first());
                }
                if (ok && m.hull) {
                  const auto h = std::max({b0, b1, b2}) - std::min({a0, a1, a2});
                  ok = h >= m.hull->lo && h <= m.hull->hi;
                }
                truth = ok;
              }
    const auto r = solve_metric(net, m);
    ASSERT_EQ(r.consistent, truth) << "case " << k;
    if (!truth) {
      ++infeasible;
      continue;
    }
    ++feasible;
    // the schedule satisfies every constraint
    std::int64_t lo = unbounded, hi = -unbounded;
    for (int i = 0; i < 3; ++i) {
      const auto& t = r.times[static_cast<std::size_t>(i)];
      ASSERT_GE(t.end - t.start, m.durations[i].lo);
      ASSERT_LE(t.end - t.start, m.durations[i].hi);
      lo = std::min(lo, t.start);
      hi = std::max(hi, t.end);
      for (int j = i + 1; j < 3; ++j)
        ASSERT_EQ(relation_between(t.start, t.end, r.times[j].start, r.times[j].end),
                  net.at(i, j).first());
    }
    EXPECT_EQ(lo, 0);
    if (m.hull) {
      ASSERT_GE(hi - lo, m.hull->lo);
      ASSERT_LE(hi - lo, m.hull->hi);
    }
  }
  EXPECT_GT(feasible, 30);
  EXPECT_GT(infeasible, 30);
}

// Brute force over integer endpoint times for networks of 4 to 6 intervals with convex relations
// (where the STP is exact), durations and a hull bound [lo, hi]: every solution, shifted so that
// its earliest start is 0, has all endpoints in 0..hi, so enumerating the intervals one by one
// over that range finds every solution. It gives the verdict and the smallest and largest hull.
struct brute_metric {
  bool feasible = false;
  std::int64_t min_hull = 0, max_hull = 0;
};

brute_metric brute_force_metric(const network& net, const metric_constraints& m) {
  const int n = net.size();
  const std::int64_t T = m.hull->hi;
  std::vector<std::int64_t> s(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
  brute_metric out;
  out.min_hull = unbounded;
  auto place = [&](auto&& self, int k, std::int64_t lo, std::int64_t hi) -> void {
    if (k == n) {
      if (lo != 0) return;  // count each solution once, in its shifted form
      const std::int64_t h = hi - lo;
      if (h < m.hull->lo || h > m.hull->hi) return;
      out.feasible = true;
      out.min_hull = std::min(out.min_hull, h);
      out.max_hull = std::max(out.max_hull, h);
      return;
    }
    const auto& d = m.durations[static_cast<std::size_t>(k)];
    for (std::int64_t a = 0; a < T; ++a)
      for (std::int64_t b = a + std::max<std::int64_t>(1, d.lo); b <= T && b - a <= d.hi; ++b) {
        const std::int64_t nlo = std::min(lo, a), nhi = std::max(hi, b);
        if (nhi - nlo > m.hull->hi) continue;
        bool ok = true;
        for (int q = 0; q < k && ok; ++q)
          ok = net.at(q, k).contains(static_cast<basic>(reference::relation_of(
              s[static_cast<std::size_t>(q)], e[static_cast<std::size_t>(q)], a, b)));
        if (!ok) continue;
        s[static_cast<std::size_t>(k)] = a;
        e[static_cast<std::size_t>(k)] = b;
        self(self, k + 1, nlo, nhi);
      }
  };
  place(place, 0, unbounded, -unbounded);
  return out;
}

TEST(Metric, AgreesWithBruteForceOnNetworksOfUpToSixIntervals) {
  std::mt19937 rng(21);
  int feasible = 0, infeasible = 0, widened = 0;
  for (int k = 0; k < 300; ++k) {
    const int n = 4 + k % 3;
    // Relations read off random integer intervals (realisable), some widened by a neighbour
    // relation when the result stays convex.
    std::vector<int> s(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      s[static_cast<std::size_t>(i)] = static_cast<int>(rng() % 6);
      e[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i)] + 1 + static_cast<int>(rng() % 3);
    }
    network net(n);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        relation r(static_cast<basic>(reference::relation_of(
            s[static_cast<std::size_t>(i)], e[static_cast<std::size_t>(i)],
            s[static_cast<std::size_t>(j)], e[static_cast<std::size_t>(j)])));
        if (k % 2) {
          const relation wider = r | static_cast<basic>(rng() % 13);
          if (is_convex(wider) && wider != r) {
            r = wider;
            ++widened;
          }
        }
        net.set(i, j, r);
      }
    metric_constraints m;
    for (int i = 0; i < n; ++i) {
      const std::int64_t lo = 1 + rng() % 3;
      m.durations.push_back(
          {lo, rng() % 4 == 0 ? unbounded : lo + static_cast<std::int64_t>(rng() % 3)});
    }
    m.hull = sample_range{static_cast<std::int64_t>(1 + rng() % 10),
                          static_cast<std::int64_t>(4 + rng() % 9)};
    const brute_metric truth = brute_force_metric(net, m);
    const auto r = solve_metric(net, m);
    ASSERT_EQ(r.consistent, truth.feasible) << "case " << k;
    if (!truth.feasible) {
      ++infeasible;
      continue;
    }
    ++feasible;
    EXPECT_EQ(r.min_hull, truth.min_hull) << "case " << k;
    EXPECT_EQ(r.max_hull, truth.max_hull) << "case " << k;
    // the schedule satisfies every constraint
    std::int64_t lo = unbounded, hi = -unbounded;
    ASSERT_EQ(r.times.size(), static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto& t = r.times[static_cast<std::size_t>(i)];
      ASSERT_GE(t.end - t.start, m.durations[static_cast<std::size_t>(i)].lo);
      ASSERT_LE(t.end - t.start, m.durations[static_cast<std::size_t>(i)].hi);
      lo = std::min(lo, t.start);
      hi = std::max(hi, t.end);
      for (int j = i + 1; j < n; ++j)
        ASSERT_TRUE(net.at(i, j).contains(static_cast<basic>(reference::relation_of(
            t.start, t.end, r.times[static_cast<std::size_t>(j)].start,
            r.times[static_cast<std::size_t>(j)].end))))
            << "case " << k;
    }
    EXPECT_EQ(lo, 0);
    EXPECT_GE(hi - lo, m.hull->lo);
    EXPECT_LE(hi - lo, m.hull->hi);
  }
  EXPECT_GT(feasible, 60);
  EXPECT_GT(infeasible, 60);
  EXPECT_GT(widened, 60);
}

}  // namespace
}  // namespace maherp::compiler::allen
