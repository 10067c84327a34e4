// The timeline sampler: the generator, supports, chi-square fits, composite instances, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "helpers.hpp"
#include "maherp/compiler/allen/relation.hpp"
#include "maherp/runtime/sampler.hpp"
#include "../allen/reference.hpp"

namespace maherp::tables_test {
namespace {

TEST(random_source, splitmix64_reference_value) {
  // First output of splitmix64 from state 0 (the reference implementation's published value).
  std::uint64_t state = 0;
  EXPECT_EQ(runtime::splitmix64(state), 0xe220a8397b1dcdafull);
  EXPECT_EQ(runtime::splitmix64(state), 0x6e789e6aa1b965f4ull);
}

// The published outputs (the reference C implementations' values, as the rand_xoshiro crate's
// `reference` tests list them): splitmix64 from 1477776061723855037, xoshiro256** from the state
// {1, 2, 3, 4}. A minimal xoshiro256** written here from the paper is checked against them, then
// random_source(seed) against it, seeded as documented by four splitmix64 outputs.
struct reference_xoshiro256ss {
  std::uint64_t s[4];
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0], s[3] ^= s[1], s[1] ^= s[2], s[0] ^= s[3], s[2] ^= t, s[3] = rotl(s[3], 45);
    return out;
  }
};

TEST(random_source, splitmix64_published_outputs) {
  std::uint64_t state = 1477776061723855037ull;
  for (const std::uint64_t want : {1985237415132408290ull, 2979275885539914483ull,
                                   13511426838097143398ull, 8488337342461049707ull,
                                   15141737807933549159ull})
    EXPECT_EQ(runtime::splitmix64(state), want);
}

TEST(random_source, xoshiro256ss_published_outputs) {
  reference_xoshiro256ss ref{{1, 2, 3, 4}};
  for (const std::uint64_t want :
       {11520ull, 0ull, 1509978240ull, 1215971899390074240ull, 1216172134540287360ull,
        607988272756665600ull, 16172922978634559625ull, 8476171486693032832ull,
        10595114339597558777ull, 2904607092377533576ull})
    ASSERT_EQ(ref.next(), want);
  // random_source(seed): the state is splitmix64's first four outputs from the seed.
  for (const std::uint64_t seed : {0ull, 1ull, 42ull, 0xdeadbeefcafef00dull}) {
    std::uint64_t st = seed;
    reference_xoshiro256ss expected{};
    for (auto& w : expected.s) w = runtime::splitmix64(st);
    runtime::random_source rng(seed);
    for (int k = 0; k < 1000; ++k) ASSERT_EQ(rng.next(), expected.next()) << "seed " << seed;
    // uniform(): the top 53 bits times 2^-53
    for (int k = 0; k < 100; ++k)
      ASSERT_EQ(rng.uniform(), static_cast<double>(expected.next() >> 11) * 0x1.0p-53);
  }
  // Seed 0: the state is splitmix64's published first outputs from 0.
  reference_xoshiro256ss zero{{0xe220a8397b1dcdafull, 0x6e789e6aa1b965f4ull, 0x06c45d188009454full,
                               0xf88bb8a8724c81ecull}};
  runtime::random_source rng0(0);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(rng0.next(), zero.next());
}

TEST(random_source, uniform_and_discrete) {
  runtime::random_source rng(42);
  double lo = 1, hi = 0, sum = 0;
  for (int i = 0; i < 100000; ++i) {
    double u = rng.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
  const std::vector<double> w = {0.0, 0.25, 0.0, 0.75, 0.0};
  int counts[5] = {};
  for (int i = 0; i < 40000; ++i) ++counts[rng.discrete(w)];
  EXPECT_EQ(counts[0] + counts[2] + counts[4], 0);
  EXPECT_NEAR(counts[1] / 40000.0, 0.25, 0.01);
  // Same seed, same sequence.
  runtime::random_source a(7), b(7);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.next(), b.next());
}

// Pearson's chi-square of observed counts against expected probabilities, merging cells with an
// expected count below 5 into one.
struct chi_square {
  double statistic = 0;
  int dof = 0;
};
chi_square pearson(const std::vector<double>& p, const std::vector<double>& counts) {
  double n = 0;
  for (double c : counts) n += c;
  chi_square out;
  double small_e = 0, small_o = 0;
  int cells = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double e = p[k] * n;
    if (e < 5) {
      small_e += e;
      small_o += counts[k];
      EXPECT_FALSE(p[k] == 0 && counts[k] > 0) << "a zero-probability cell was drawn";
      continue;
    }
    out.statistic += (counts[k] - e) * (counts[k] - e) / e;
    ++cells;
  }
  if (small_e > 0) {
    out.statistic += (small_o - small_e) * (small_o - small_e) / small_e;
    ++cells;
  }
  out.dof = cells - 1;
  return out;
}
// Upper 0.001 quantile of chi-square with k degrees of freedom (Wilson-Hilferty), a bound a
// correct sampler exceeds once in a thousand seeds.
double chi_square_bound(int k) {
  const double z = 3.090232;  // Phi^-1(0.999)
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

runtime::sample_result draw(const runtime::tables& t, std::uint64_t seed, std::int64_t T) {
  runtime::sample_options o;
  o.seed = seed;
  o.duration = T;
  return runtime::sample_timeline(t, o);
}

TEST(sampler, segments_lie_in_their_supports_and_streams_are_contiguous) {
  auto t = tables_of(handover_task);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    auto r = draw(t, seed, 1500);
    std::map<int, std::int64_t> next_start;
    for (const auto& x : r.intervals) {
      if (x.level != 0) continue;
      const auto& d = t.labels[static_cast<std::size_t>(x.label)].duration;
      ASSERT_GE(x.end - x.start, d.min);
      ASSERT_LE(x.end - x.start, d.max);
      ASSERT_EQ(t.labels[static_cast<std::size_t>(x.label)].stream, x.stream);
      ASSERT_EQ(x.start, next_start[x.stream]) << "consecutive segments meet";
      ASSERT_LT(x.start, 1500);
      next_start[x.stream] = x.end;
    }
  }
}

TEST(sampler, durations_and_transitions_fit_the_tables) {
  auto t = tables_of(handover_task);
  const auto grasp = *t.find_label("grasp");
  const auto& d = t.labels[static_cast<std::size_t>(grasp)].duration;
  std::vector<double> hist(d.size(), 0.0);
  // Transition counts out of `release` on right_hand: to reach, or end.
  double release_to_reach = 0, release_to_end = 0, reach_to_grasp = 0, reach_to_reach = 0;
  const auto reach = *t.find_label("reach"), release = *t.find_label("release");
  for (std::uint64_t seed = 1000; seed < 1400; ++seed) {
    auto r = draw(t, seed, 3000);
    const runtime::sampled_interval* prev = nullptr;
    for (const auto& x : r.intervals) {
      if (x.level != 0 || x.stream != 0) continue;
      if (x.label == grasp) hist[static_cast<std::size_t>(x.end - x.start - d.min)] += 1;
      if (prev && prev->label == release)
        (x.label == reach ? release_to_reach : release_to_end) += 1;
      if (prev && prev->label == reach) (x.label == grasp ? reach_to_grasp : reach_to_reach) += 1;
      prev = &x;
    }
    // A stream that stopped early ended after `release`: the `end` transition.
    if (prev && prev->label == release && prev->end < 3000) release_to_end += 1;
  }
  auto c = pearson(d.pmf, hist);
  EXPECT_GT(c.dof, 10);
  EXPECT_LT(c.statistic, chi_square_bound(c.dof)) << "dof " << c.dof;
  auto tr = pearson({0.7, 0.3}, {release_to_reach, release_to_end});
  EXPECT_LT(tr.statistic, chi_square_bound(1));
  auto tg = pearson({0.9, 0.1}, {reach_to_grasp, reach_to_reach});
  EXPECT_LT(tg.statistic, chi_square_bound(1));
  EXPECT_GT(release_to_reach + release_to_end, 500);
}

TEST(sampler, a_wrong_pmf_fails_the_same_fit) {
  // The fit above can fail: against a shifted pmf the statistic is far beyond the bound.
  auto t = tables_of(handover_task);
  const auto grasp = *t.find_label("grasp");
  const auto& d = t.labels[static_cast<std::size_t>(grasp)].duration;
  std::vector<double> hist(d.size(), 0.0);
  for (std::uint64_t seed = 1000; seed < 1100; ++seed) {
    for (const auto& x : draw(t, seed, 3000).intervals)
      if (x.label == grasp) hist[static_cast<std::size_t>(x.end - x.start - d.min)] += 1;
  }
  std::vector<double> shifted(d.size(), 0.0);
  for (std::size_t k = 0; k + 2 < d.size(); ++k) shifted[k + 2] = d.pmf[k];
  shifted[0] += d.pmf[d.size() - 2] + d.pmf[d.size() - 1];
  auto c = pearson(shifted, hist);
  EXPECT_GT(c.statistic, chi_square_bound(c.dof));
}

// Every composite instance: distinct children, labels from the slots, the hull as its interval,
// every child pair in the relation matrix and the admissible masks (relations decided with the
// Allen engine's own endpoint function), and no child used twice at a level.
void check_instances(const runtime::tables& t, const runtime::sample_result& r,
                     std::size_t* found = nullptr) {
  std::set<int> used;
  for (const auto& x : r.intervals) {
    if (x.level == 0) continue;
    if (found) ++*found;
    const auto& c = t.composites[static_cast<std::size_t>(
        t.labels[static_cast<std::size_t>(x.label)].composite)];
    ASSERT_EQ(x.children.size(), c.slots.size());
    std::int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (std::size_t i = 0; i < x.children.size(); ++i) {
      const auto& a = r.intervals[static_cast<std::size_t>(x.children[i])];
      ASSERT_EQ(a.level, x.level - 1);
      ASSERT_TRUE(used.insert(x.children[i]).second) << "child used twice";
      const auto& alts = c.slots[i].labels;
      ASSERT_NE(std::find(alts.begin(), alts.end(), a.label), alts.end());
      lo = std::min(lo, a.start);
      hi = std::max(hi, a.end);
      for (std::size_t j = 0; j < x.children.size(); ++j) {
        if (i == j) continue;
        const auto& b = r.intervals[static_cast<std::size_t>(x.children[j])];
        const int k =
            static_cast<int>(compiler::allen::relation_between(a.start, a.end, b.start, b.end));
        ASSERT_TRUE(c.relation(i, j) >> k & 1) << c.name << " slots " << i << "," << j;
        ASSERT_TRUE(t.admissible_mask(static_cast<std::size_t>(a.label),
                                      static_cast<std::size_t>(b.label)) >>
                        k &
                    1);
      }
    }
    EXPECT_EQ(x.start, lo);
    EXPECT_EQ(x.end, hi);
    EXPECT_GE(hi - lo, c.duration_min);
    EXPECT_LE(hi - lo, c.duration_max);
  }
}

TEST(sampler, composite_instances_satisfy_their_relations) {
  auto t = tables_of(handover_task);
  std::size_t found = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) check_instances(t, draw(t, seed, 3000), &found);
  EXPECT_GT(found, 50u);
}

TEST(sampler, cross_stream_and_higher_level_instances) {
  auto t = tables_of(R"(task x {
    sampling 10 Hz;
    streams s1, s2;
    level 0 m {
      label a on s1 duration within [2 samples, 6 samples];
      label b on s1 duration within [2 samples, 4 samples];
      label c on s2 duration within [1 samples, 8 samples];
    }
    level 1 act {
      composite k { x: a; y: c; x during | starts | overlaps | equals y; }
      composite j { u: a | b; v: b; u meets v; }
    }
    level 2 top { composite z { p: k; q: j; p before | meets | overlaps q; } }
    transitions on s1 { initial : a 1/2 | b 1/2; a -> a 0.3 | b 0.7; b -> a 0.5 | b 0.5; }
    transitions on s2 { initial : c 1; c -> c 1; }
  })");
  std::size_t found = 0, top = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    auto r = draw(t, seed, 400);
    check_instances(t, r, &found);
    for (const auto& x : r.intervals) top += x.level == 2;
  }
  EXPECT_GT(found, 100u);
  EXPECT_GT(top, 10u);
}

// The composite-instance search of docs/tables.md ("Composite instances") by brute force: at each
// anchor (intervals sorted by start, end, stream, label), composite and anchor slot, every
// assignment of unused later intervals to the other slots is enumerated and the first in
// depth-first order (lexicographic in slot order, candidates in sort order) that satisfies the
// relations, the hard admissible masks, the hard composition rules and the hull bounds is taken.
// The relation test is written here from the tables' fields, not with the sampler's helper.
struct reference_instance {
  int label = 0;
  int level = 0;
  std::vector<int> children;  // indices into the sample's intervals, by slot
};

bool reference_pair_allowed(const runtime::tables& t, const runtime::composite_table& c,
                            std::size_t i, std::size_t j, const runtime::sampled_interval& x,
                            const runtime::sampled_interval& y) {
  const int k = compiler::allen::reference::relation_of(x.start, x.end, y.start, y.end);
  const auto converse = [](int b) { return b == 6 ? 6 : (b < 6 ? b + 7 : b - 7); };
  if (!((c.relations[i * c.slots.size() + j] >> k) & 1)) return false;
  const auto L = t.labels.size();
  if (!((t.admissible.masks[static_cast<std::size_t>(x.label) * L + static_cast<std::size_t>(y.label)] >> k) & 1))
    return false;
  for (const auto& rule : t.levels[static_cast<std::size_t>(c.level)].composition) {
    if (rule.confidence < 1) continue;  // soft rules do not restrict instances
    if (rule.a == x.label && rule.b == y.label && !((rule.relations >> k) & 1)) return false;
    if (rule.a == y.label && rule.b == x.label && !((rule.relations >> converse(k)) & 1)) return false;
  }
  return true;
}

// Whether `pick` (positions into `order`, by slot) is an instance of c.
bool reference_fits(const runtime::tables& t, const runtime::composite_table& c,
                    const std::vector<runtime::sampled_interval>& all, const std::vector<int>& order,
                    const std::vector<std::size_t>& pick) {
  std::int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (std::size_t i = 0; i < pick.size(); ++i) {
    const auto& x = all[static_cast<std::size_t>(order[pick[i]])];
    const auto& alts = c.slots[i].labels;
    if (std::find(alts.begin(), alts.end(), x.label) == alts.end()) return false;
    for (std::size_t j = 0; j < i; ++j) {
      if (pick[j] == pick[i]) return false;
      const auto& y = all[static_cast<std::size_t>(order[pick[j]])];
      if (!reference_pair_allowed(t, c, i, j, x, y) || !reference_pair_allowed(t, c, j, i, y, x))
        return false;
    }
    lo = std::min(lo, x.start);
    hi = std::max(hi, x.end);
  }
  return hi - lo >= c.duration_min && hi - lo <= c.duration_max;
}

// Calls visit(pick) for every assignment of positions in [first, m) to the slots other than
// `fixed` (which holds `fixed_at`), in lexicographic order of slot order; stops when visit does.
template <class F>
bool each_assignment(std::size_t slots, std::size_t fixed, std::size_t fixed_at, std::size_t first,
                     std::size_t m, std::vector<std::size_t>& pick, std::size_t slot, F&& visit) {
  if (slot == slots) return visit(pick);
  if (slot == fixed) {
    pick[slot] = fixed_at;
    return each_assignment(slots, fixed, fixed_at, first, m, pick, slot + 1, visit);
  }
  for (std::size_t q = first; q < m; ++q) {
    pick[slot] = q;
    if (each_assignment(slots, fixed, fixed_at, first, m, pick, slot + 1, visit)) return true;
  }
  return false;
}

struct reference_search {
  std::vector<reference_instance> instances;
  bool maximal = true;  // no unused intervals of a level form an instance at the end
};

reference_search reference_composites(const runtime::tables& t,
                                      std::vector<runtime::sampled_interval> all) {
  reference_search out;
  int max_level = 0;
  for (const auto& c : t.composites) max_level = std::max(max_level, c.level);
  for (int h = 1; h <= max_level; ++h) {
    std::vector<int> order;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (all[k].level == h - 1) order.push_back(static_cast<int>(k));
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const auto &x = all[static_cast<std::size_t>(a)], &y = all[static_cast<std::size_t>(b)];
      return std::tie(x.start, x.end, x.stream, x.label) < std::tie(y.start, y.end, y.stream, y.label);
    });
    const std::size_t m = order.size();
    std::vector<bool> used(m, false);
    const auto unused = [&](const std::vector<std::size_t>& pick) {
      for (std::size_t q : pick)
        if (used[q]) return false;
      return true;
    };
    for (std::size_t a = 0; a < m; ++a) {
      bool taken = false;
      for (const auto& c : t.composites) {
        if (c.level != h || taken) continue;
        for (std::size_t slot = 0; slot < c.slots.size() && !taken && !used[a]; ++slot) {
          std::vector<std::size_t> pick(c.slots.size());
          taken = each_assignment(c.slots.size(), slot, a, a + 1, m, pick, 0, [&](auto& p) {
            if (!unused(p) || !reference_fits(t, c, all, order, p)) return false;
            reference_instance x{c.label, h, {}};
            runtime::sampled_interval hull;
            hull.label = c.label;
            hull.level = h;
            hull.start = INT64_MAX;
            hull.end = INT64_MIN;
            for (std::size_t q : p) {
              used[q] = true;
              x.children.push_back(order[q]);
              hull.start = std::min(hull.start, all[static_cast<std::size_t>(order[q])].start);
              hull.end = std::max(hull.end, all[static_cast<std::size_t>(order[q])].end);
              hull.children.push_back(order[q]);
            }
            out.instances.push_back(x);
            all.push_back(hull);
            return true;
          });
        }
      }
    }
    // Maximality: no assignment of unused intervals (any earliest one as anchor) is an instance.
    for (const auto& c : t.composites) {
      if (c.level != h) continue;
      std::vector<std::size_t> pick(c.slots.size());
      if (each_assignment(c.slots.size(), c.slots.size(), 0, 0, m, pick, 0, [&](auto& p) {
            return unused(p) && reference_fits(t, c, all, order, p);
          }))
        out.maximal = false;
    }
  }
  return out;
}

TEST(sampler, composite_instances_equal_a_brute_force_search) {
  // Two streams; level 1: a same-stream composite and a cross-stream one restricted by a hard
  // admissible rule; level 2: a composite of level-1 instances restricted by a hard composition
  // rule. Short timelines keep the enumeration small and every search within its budget.
  auto t = tables_of(R"(task nest {
    sampling 10 Hz;
    streams left, right;
    level 0 movement {
      label p, q on left duration uniform(0.1 s, 0.4 s);
      label h, k on right duration uniform(0.2 s, 0.6 s);
    }
    level 1 action {
      composite pair { x: p; y: q | p; x meets y; }
      composite cross { x: p | q; y: h | k; x during | overlaps | starts | finishes y; duration within [0.2 s, 0.8 s]; }
    }
    level 2 activity {
      composite two { u: pair; v: pair | cross; u before | meets | overlaps v; duration within [0.5 s, 2 s]; }
      composition { pair, cross : before | meets; }
    }
    admissible { p, k : before | meets | after | met_by; }
    transitions on left { initial : p 0.5 | q 0.5; p -> q 0.5 | p 0.4 | end 0.1; q -> p 0.6 | q 0.3 | end 0.1; }
    transitions on right { initial : h 1; h -> k 0.6 | h 0.3 | end 0.1; k -> h 0.9 | end 0.1; }
  })");
  ASSERT_EQ(t.composites.size(), 3u);
  std::size_t level1 = 0, level2 = 0, cross = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const auto r = draw(t, seed, 50);
    ASSERT_EQ(r.budget_exhausted, 0u);
    std::vector<runtime::sampled_interval> segments;
    for (const auto& x : r.intervals)
      if (x.level == 0) segments.push_back(x);
    ASSERT_EQ(segments.size() + 0, static_cast<std::size_t>(std::count_if(
        r.intervals.begin(), r.intervals.end(), [](const auto& x) { return x.level == 0; })));
    // level-0 segments come first, so the reference's indices are the sample's
    for (std::size_t k = 0; k < segments.size(); ++k) ASSERT_EQ(r.intervals[k].level, 0);
    const auto ref = reference_composites(t, segments);
    EXPECT_TRUE(ref.maximal) << "seed " << seed;
    ASSERT_EQ(r.intervals.size(), segments.size() + ref.instances.size()) << "seed " << seed;
    for (std::size_t k = 0; k < ref.instances.size(); ++k) {
      const auto& x = r.intervals[segments.size() + k];
      EXPECT_EQ(x.label, ref.instances[k].label) << "seed " << seed << " instance " << k;
      EXPECT_EQ(x.level, ref.instances[k].level) << "seed " << seed << " instance " << k;
      EXPECT_EQ(x.children, ref.instances[k].children) << "seed " << seed << " instance " << k;
      (x.level == 1 ? level1 : level2)++;
      cross += t.labels[static_cast<std::size_t>(x.label)].name == "cross";
    }
  }
  EXPECT_GT(level1, 300u);
  EXPECT_GT(level2, 50u);
  EXPECT_GT(cross, 50u);
}

TEST(sampler, same_seed_same_bytes_and_seeds_differ) {
  auto t = tables_of(handover_task);
  auto a = runtime::write_intervals(runtime::to_intervals_file(t, draw(t, 5, 1500)));
  auto b = runtime::write_intervals(runtime::to_intervals_file(t, draw(t, 5, 1500)));
  auto c = runtime::write_intervals(runtime::to_intervals_file(t, draw(t, 6, 1500)));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_TRUE(runtime::validate_intervals(runtime::to_intervals_file(t, draw(t, 5, 1500))).empty());
}

TEST(sampler, parse_duration) {
  EXPECT_EQ(*runtime::parse_sample_duration("30s", 0.02), 1500);
  EXPECT_EQ(*runtime::parse_sample_duration("30 s", 0.02), 1500);
  EXPECT_EQ(*runtime::parse_sample_duration("500ms", 0.02), 25);
  EXPECT_EQ(*runtime::parse_sample_duration("100samples", 0.02), 100);
  EXPECT_EQ(*runtime::parse_sample_duration("1.5s", 0.01), 150);
  for (const char* bad : {"30", "s", "", "-1s", "1.5samples", "10 min", "0ms", "1e99s", "abc"}) {
    const auto r = runtime::parse_sample_duration(bad, 0.02);
    EXPECT_FALSE(r) << bad;
    EXPECT_FALSE(r.error().empty()) << bad;
  }
}

}  // namespace
}  // namespace maherp::tables_test
