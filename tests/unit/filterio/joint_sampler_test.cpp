// The sampler draws from the joint prior of docs/filter.md: its frequencies of whole level-0
// segmentations match an independent brute-force enumeration of that model (chi-square), and a
// hard cross-stream rule never appears in a sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "maherp/runtime/sampler.hpp"
#include "small_tables.hpp"

namespace rt = maherp::runtime;
using namespace maherp::filterio_test;

namespace {

// Relations, numbered as in the interfaces spec.
constexpr int before = 0, meets = 1, overlaps = 2, starts = 3, during = 4, equals = 6;
constexpr int after = 7, met_by = 8, started_by = 10;

// Two streams: hand (a1, a2) and eye (b1, b2), durations of 1 to 3 samples, `end` possible.
rt::tables two_streams() {
  return make_tables({"hand", "eye"},
                     {{"a1", 0, 1, {0.5, 0.3, 0.2}},
                      {"a2", 0, 2, {0.6, 0.4}},
                      {"b1", 1, 1, {0.3, 0.4, 0.3}},
                      {"b2", 1, 1, {0.5, 0.5}}},
                     {{0.6, 0.4}, {0.5, 0.5}},
                     {{0.2, 0.6, 0.2, 0.7, 0.1, 0.2}, {0.1, 0.8, 0.1, 0.6, 0.3, 0.1}});
}

// Hard and soft rules across and within streams.
rt::tables with_rules() {
  auto t = two_streams();
  const auto all = rt::all_relations;
  restrict(t, 1, 2, all & ~bit(during));          // a2 never during b1
  restrict(t, 0, 3, all & ~bit(equals));          // a1 never equals b2
  restrict(t, 1, 1, all & ~bit(meets) & ~bit(met_by));  // a2 never follows a2
  // a1 and b1 never start together (whichever ends first, or both, breaks the rule): a draw where
  // they do reaches a dead end, so the reference's conditioning on survival is exercised.
  restrict(t, 0, 2, all & ~bit(starts) & ~bit(equals) & ~bit(started_by));
  soften(t, 0, 2, bit(overlaps) | bit(starts) | bit(during), 0.8);  // a1, b1: usually inside
  soften(t, 1, 3, bit(meets), 0.9);  // a2 meets b2, or else a tenth of the weight
  return t;
}

// ---- The reference: the model of docs/filter.md, enumerated path by path --------------------
// A segment of the path so far; end < 0 while open.
struct seg {
  int stream, label;
  std::int64_t start, end;
};

int relation(std::int64_t s1, std::int64_t e1, std::int64_t s2, std::int64_t e2) {
  return rt::basic_relation_between(s1, e1, s2, e2);
}

// The relation between x and y if every completion of their open ends (> t) gives the same one.
std::optional<int> determined(const seg& x, const seg& y, std::int64_t t) {
  std::optional<int> out;
  for (std::int64_t ex : {t + 1, t + 2, t + 3}) {
    for (std::int64_t ey : {t + 1, t + 2, t + 3}) {
      const int k = relation(x.start, x.end >= 0 ? x.end : ex, y.start, y.end >= 0 ? y.end : ey);
      if (out && *out != k) return std::nullopt;
      out = k;
    }
  }
  return out;
}

// Scored pairs: on different streams when they intersect or meet; on one stream when consecutive.
bool scored(const seg& x, const seg& y, int k) {
  if (x.stream == y.stream) return k == meets || k == met_by;
  return k != before && k != after;
}

double hazard(const rt::tables& t, int label, std::int64_t r) {
  const auto& d = t.labels[static_cast<std::size_t>(label)].duration;
  if (r < d.min) return 0;
  return d.pmf[static_cast<std::size_t>(r - d.min)] /
         d.survival[static_cast<std::size_t>(r - d.min)];
}

struct path_state {
  std::vector<seg> segs;
  std::vector<int> open;  // per stream: index into segs, -1 once ended
  std::set<std::pair<int, int>> decided;
};

// The key of a path: per sample, per stream, the open segment's label and start, or '-' ended.
std::string key_of(const rt::tables& t, const std::vector<std::vector<std::pair<int, std::int64_t>>>& states) {
  std::string k;
  for (const auto& at : states) {
    for (auto [label, start] : at)
      k += label < 0 ? std::string("-") : t.labels[static_cast<std::size_t>(label)].name + "@" + std::to_string(start);
    k += '|';
  }
  return k;
}

// P(path) for every path of T samples without a dead end, normalised (conditioned on survival).
std::map<std::string, double> enumerate_prior(const rt::tables& t, std::int64_t T, bool use_psi) {
  std::map<std::string, double> out;
  const std::size_t S = t.streams.size();
  std::vector<std::vector<std::pair<int, std::int64_t>>> states;
  auto snapshot = [&](const path_state& p) {
    std::vector<std::pair<int, std::int64_t>> at;
    for (std::size_t s = 0; s < S; ++s)
      at.push_back(p.open[s] < 0 ? std::pair<int, std::int64_t>{-1, 0}
                                 : std::pair{p.segs[p.open[s]].label, p.segs[p.open[s]].start});
    return at;
  };
  // The successors of p at the step to sample t with their weights w(e).
  auto successors = [&](const path_state& p, std::int64_t time) {
    std::vector<std::pair<path_state, double>> succ;
    // choice per stream: -1 continue (or stay ended), 0..n-1 next label, n end.
    std::vector<int> choice(S, -1);
    std::function<void(std::size_t, double)> rec = [&](std::size_t s, double chain) {
      if (s == S) {
        path_state q = p;
        for (std::size_t u = 0; u < S; ++u) {
          if (choice[u] < 0) continue;
          q.segs[q.open[u]].end = time;
          const auto& st = t.streams[u];
          if (choice[u] == static_cast<int>(st.labels.size())) {
            q.open[u] = -1;
          } else {
            q.segs.push_back({static_cast<int>(u), st.labels[choice[u]], time, -1});
            q.open[u] = static_cast<int>(q.segs.size()) - 1;
          }
        }
        double w = chain;
        for (std::size_t i = 0; i < q.segs.size(); ++i) {
          for (std::size_t j = i + 1; j < q.segs.size(); ++j) {
            if (q.decided.contains({static_cast<int>(i), static_cast<int>(j)})) continue;
            auto k = determined(q.segs[i], q.segs[j], time);
            if (!k) continue;
            q.decided.insert({static_cast<int>(i), static_cast<int>(j)});
            if (use_psi && scored(q.segs[i], q.segs[j], *k))
              w *= t.plausibility(q.segs[i].label, q.segs[j].label, *k);
          }
        }
        if (w > 0) succ.push_back({std::move(q), w});
        return;
      }
      if (p.open[s] < 0) {
        choice[s] = -1;
        rec(s + 1, chain);
        return;
      }
      const auto& x = p.segs[p.open[s]];
      const double h = hazard(t, x.label, time - x.start);
      choice[s] = -1;
      if (h < 1) rec(s + 1, chain * (1 - h));
      const auto& st = t.streams[s];
      std::size_t from = 0;
      while (st.labels[from] != x.label) ++from;
      for (std::size_t j = 0; j <= st.labels.size() && h > 0; ++j) {
        const double pj = st.transition(from, j);
        if (pj <= 0) continue;
        choice[s] = static_cast<int>(j);
        rec(s + 1, chain * h * pj);
      }
      choice[s] = -1;
    };
    rec(0, 1.0);
    return succ;
  };
  // Whether the chain can go on from p (at sample `time`) until every segment open now has
  // ended: the sampler keeps those segments whole, so it draws the prior of T samples
  // conditioned on that (docs/filter.md, "What maherp sample draws").
  std::function<bool(const path_state&, std::int64_t, const std::vector<int>&)> completes =
      [&](const path_state& p, std::int64_t time, const std::vector<int>& pending) {
        bool all_ended = true;
        for (int i : pending) all_ended = all_ended && p.segs[i].end >= 0;
        if (all_ended) return true;
        for (const auto& [q, w] : successors(p, time + 1))
          if (completes(q, time + 1, pending)) return true;
        return false;
      };
  // The future depends only on the open segments (earlier ones can no longer intersect or meet
  // a new one), so the answer is kept per state.
  std::map<std::string, bool> memo;
  auto completable = [&](const path_state& p, std::int64_t time) {
    const std::string key = key_of(t, {snapshot(p)});
    if (auto it = memo.find(key); it != memo.end()) return it->second;
    std::vector<int> pending;
    for (int i : p.open)
      if (i >= 0) pending.push_back(i);
    return memo[key] = completes(p, time, pending);
  };
  std::function<void(const path_state&, std::int64_t, double)> walk =
      [&](const path_state& p, std::int64_t time, double prob) {
        states.push_back(snapshot(p));
        if (time + 1 == T) {
          if (completable(p, time)) out[key_of(t, states)] += prob;
        } else {
          auto succ = successors(p, time + 1);
          double W = 0;
          for (const auto& [q, w] : succ) W += w;
          for (const auto& [q, w] : succ) walk(q, time + 1, prob * w / W);  // W = 0: a dead end
        }
        states.pop_back();
      };
  // t = 0: every combination of first labels.
  std::function<void(std::size_t, path_state&, double)> first = [&](std::size_t s, path_state& p,
                                                                   double prob) {
    if (s == S) {
      walk(p, 0, prob);
      return;
    }
    const auto& st = t.streams[s];
    for (std::size_t i = 0; i < st.labels.size(); ++i) {
      if (st.initial[i] <= 0) continue;
      p.segs.push_back({static_cast<int>(s), st.labels[i], 0, -1});
      p.open[s] = static_cast<int>(p.segs.size()) - 1;
      first(s + 1, p, prob * st.initial[i]);
      p.segs.pop_back();
    }
  };
  path_state p0;
  p0.open.assign(S, -1);
  first(0, p0, 1.0);
  double total = 0;
  for (const auto& [k, v] : out) total += v;
  for (auto& [k, v] : out) v /= total;
  return out;
}

// The key of a sampled timeline over its first T samples.
std::string key_of_sample(const rt::tables& t, const rt::sample_result& r, std::int64_t T) {
  std::vector<std::vector<std::pair<int, std::int64_t>>> states;
  for (std::int64_t time = 0; time < T; ++time) {
    std::vector<std::pair<int, std::int64_t>> at(t.streams.size(), {-1, 0});
    for (const auto& x : r.intervals)
      if (x.level == 0 && x.start <= time && time < x.end) at[x.stream] = {x.label, x.start};
    states.push_back(at);
  }
  return key_of(t, states);
}

// Upper 0.1% point of chi-square with k degrees of freedom (Wilson-Hilferty; z = 3.0902).
double chi_square_999(double k) {
  const double z = 3.0902, a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

struct chi_square {
  double statistic = 0;
  int dof = 0;
};

// Pearson's statistic of counts against probabilities; cells expecting fewer than 5 are pooled.
chi_square pearson(const std::map<std::string, double>& p, const std::map<std::string, double>& n,
                   double total) {
  chi_square c;
  double pooled_e = 0, pooled_o = 0;
  int cells = 0;
  for (const auto& [k, pk] : p) {
    const double e = pk * total;
    const double o = n.contains(k) ? n.at(k) : 0.0;
    if (e < 5) {
      pooled_e += e;
      pooled_o += o;
      continue;
    }
    c.statistic += (o - e) * (o - e) / e;
    ++cells;
  }
  // Sampled keys the model gives probability 0 fall into the pool too (and blow it up).
  for (const auto& [k, o] : n)
    if (!p.contains(k)) pooled_o += o;
  if (pooled_e > 0 || pooled_o > 0) {
    c.statistic += (pooled_o - pooled_e) * (pooled_o - pooled_e) / std::max(pooled_e, 1e-300);
    ++cells;
  }
  c.dof = cells - 1;
  return c;
}

std::map<std::string, double> sampled_frequencies(const rt::tables& t, std::int64_t T, int n,
                                                  std::uint64_t& rejections) {
  std::map<std::string, double> counts;
  for (int i = 0; i < n; ++i) {
    rt::sample_options o;
    o.seed = 1'000'003u * static_cast<std::uint64_t>(i) + 17;
    o.duration = T;
    auto r = rt::sample_timeline(t, o);
    EXPECT_TRUE(r.failure.empty()) << r.failure;
    rejections += r.rejections;
    counts[key_of_sample(t, r, T)] += 1;
  }
  return counts;
}

}  // namespace

TEST(joint_sampler, reference_sums_to_one_and_rules_change_it) {
  const auto free = enumerate_prior(two_streams(), 5, true);
  const auto ruled = enumerate_prior(with_rules(), 5, true);
  EXPECT_GT(free.size(), 50u);
  EXPECT_LT(ruled.size(), free.size());  // the hard rules remove segmentations
  double sum = 0;
  for (const auto& [k, v] : ruled) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

// Significance level 0.001 (upper 0.1% point), fixed seeds: the test is deterministic.
TEST(joint_sampler, segmentation_frequencies_match_the_model_over_six_samples) {
  const auto t = with_rules();
  const std::int64_t T = 6;
  const int n = 30000;
  const auto p = enumerate_prior(t, T, true);
  std::uint64_t rejections = 0;
  const auto counts = sampled_frequencies(t, T, n, rejections);
  EXPECT_GT(rejections, 1000u);  // dead ends happened and were redrawn
  const auto c = pearson(p, counts, n);
  EXPECT_GT(c.dof, 30);
  EXPECT_LT(c.statistic, chi_square_999(c.dof)) << "dof " << c.dof;
  std::printf("chi-square %.1f, %d degrees of freedom, 0.1%% bound %.1f, %zu segmentations, "
              "%llu rejections in %d draws\n",
              c.statistic, c.dof, chi_square_999(c.dof), p.size(),
              static_cast<unsigned long long>(rejections), n);
  // The same counts against the streams drawn independently (psi = 1): far off, so the test above
  // can tell the two models apart.
  const auto independent = enumerate_prior(t, T, false);
  const auto wrong = pearson(independent, counts, n);
  EXPECT_GT(wrong.statistic, 5 * chi_square_999(wrong.dof));
}

TEST(joint_sampler, without_rules_the_streams_are_independent_chains) {
  const auto t = two_streams();
  const std::int64_t T = 6;
  const int n = 20000;
  std::uint64_t rejections = 0;
  const auto counts = sampled_frequencies(t, T, n, rejections);
  const auto c = pearson(enumerate_prior(t, T, false), counts, n);
  EXPECT_LT(c.statistic, chi_square_999(c.dof)) << "dof " << c.dof;
  EXPECT_EQ(rejections, 0u);  // without hard rules there is no dead end
}

TEST(joint_sampler, an_excluded_relation_never_appears) {
  auto t = two_streams();
  // a1 may not overlap, start or be during b1 (either way round); a2 may only meet or be before b2.
  restrict(t, 0, 2, rt::all_relations & ~bit(overlaps) & ~bit(starts) & ~bit(during));
  restrict(t, 1, 3, bit(before) | bit(meets) | bit(after) | bit(met_by));
  std::map<int, int> seen;
  std::uint64_t rejections = 0;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    rt::sample_options o;
    o.seed = seed;
    o.duration = 40;
    auto r = rt::sample_timeline(t, o);
    ASSERT_TRUE(r.failure.empty()) << r.failure;
    rejections += r.rejections;
    for (const auto& x : r.intervals) {
      for (const auto& y : r.intervals) {
        if (x.stream == y.stream || x.level || y.level) continue;
        const int k = rt::basic_relation_between(x.start, x.end, y.start, y.end);
        ++seen[k];
        ASSERT_TRUE(t.admissible_mask(x.label, y.label) & bit(k))
            << t.labels[x.label].name << " " << rt::relation_name(k) << " "
            << t.labels[y.label].name << " seed " << seed;
      }
    }
  }
  EXPECT_GT(seen[overlaps], 100);  // other pairs still overlap: the check looked at real pairs
}

TEST(joint_sampler, a_model_without_timelines_fails_clearly) {
  auto t = make_tables({"hand", "eye"}, {{"a", 0, 2, {1.0}}, {"b", 1, 3, {1.0}}}, {{1.0}, {1.0}},
                       {{0.0, 1.0}, {0.0, 1.0}});
  // a (2 samples) and b (3 samples) both start at 0: a ends first, so a starts b; forbid that.
  restrict(t, 0, 1, rt::all_relations & ~bit(starts));
  rt::sample_options o;
  o.seed = 1;
  o.duration = 10;
  o.max_rejections = 20;
  auto r = rt::sample_timeline(t, o);
  EXPECT_TRUE(r.intervals.empty());
  EXPECT_EQ(r.rejections, 20u);
  EXPECT_NE(r.failure.find("dead end (last at sample 2)"), std::string::npos) << r.failure;
}

TEST(joint_sampler, same_seed_same_timeline) {
  const auto t = with_rules();
  rt::sample_options o;
  o.seed = 99;
  o.duration = 200;
  auto a = rt::sample_timeline(t, o), b = rt::sample_timeline(t, o);
  ASSERT_EQ(a.intervals.size(), b.intervals.size());
  for (std::size_t i = 0; i < a.intervals.size(); ++i) {
    EXPECT_EQ(a.intervals[i].start, b.intervals[i].start);
    EXPECT_EQ(a.intervals[i].label, b.intervals[i].label);
  }
}
