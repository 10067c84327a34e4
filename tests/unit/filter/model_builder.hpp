// Random and hand-made tables for the filter tests (level-0 streams, admissible rules,
// composites), built directly as runtime tables.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "maherp/runtime/tables.hpp"

namespace filter_test {

using namespace maherp::runtime;

struct stream_spec {
  int labels = 2;
  int min_lo = 1, min_hi = 2;  // duration min drawn in [min_lo, min_hi]
  int extra = 3;               // max = min + [0, extra]
  double end_weight = 0;       // weight of `end` in each transition row (0: never ends)
};

inline std::vector<double> random_simplex(std::mt19937_64& rng, std::size_t n,
                                          double floor = 0.05) {
  std::uniform_real_distribution<double> u(floor, 1.0);
  std::vector<double> v(n);
  double s = 0;
  for (auto& x : v) s += (x = u(rng));
  for (auto& x : v) x /= s;
  return v;
}

// Streams of random semi-Markov chains; every relation admissible, no rules.
inline tables random_tables(std::mt19937_64& rng, const std::vector<stream_spec>& specs,
                            bool self_transitions = true) {
  tables t;
  t.task = "random";
  t.dt = 0.01;
  level_table l0;
  l0.index = 0;
  l0.name = "level0";
  t.levels.push_back(l0);
  for (std::size_t s = 0; s < specs.size(); ++s) {
    stream_table st;
    st.name = "s" + std::to_string(s);
    const int L = specs[s].labels;
    for (int i = 0; i < L; ++i) {
      label_table lt;
      lt.name = st.name + "_l" + std::to_string(i);
      lt.level = 0;
      lt.stream = static_cast<int>(s);
      std::uniform_int_distribution<int> mn(specs[s].min_lo, specs[s].min_hi);
      std::uniform_int_distribution<int> ex(0, specs[s].extra);
      lt.duration.min = mn(rng);
      lt.duration.max = lt.duration.min + ex(rng);
      lt.duration.pmf =
          random_simplex(rng, static_cast<std::size_t>(lt.duration.max - lt.duration.min + 1));
      derive_duration(lt.duration);
      st.labels.push_back(static_cast<int>(t.labels.size()));
      t.levels[0].labels.push_back(static_cast<int>(t.labels.size()));
      t.labels.push_back(lt);
    }
    st.initial = random_simplex(rng, static_cast<std::size_t>(L));
    for (int i = 0; i < L; ++i) {
      auto row = random_simplex(rng, static_cast<std::size_t>(L));
      if (!self_transitions && L > 1) {
        row[static_cast<std::size_t>(i)] = 0;
        double z = 0;
        for (double x : row) z += x;
        for (double& x : row) x /= z;
      }
      const double e = specs[s].end_weight;
      for (double& x : row) x *= 1 - e;
      row.push_back(e);
      st.transitions.insert(st.transitions.end(), row.begin(), row.end());
    }
    t.streams.push_back(st);
  }
  const std::size_t n = t.labels.size();
  t.admissible.masks.assign(n * n, all_relations);
  for (std::size_t i = 0; i < n; ++i) t.admissible.masks[i * n + i] = all_relations;
  return t;
}

// A hard rule: a -> b only within `allowed` (the converse entry kept consistent).
inline void add_hard(tables& t, int a, int b, relation_mask allowed) {
  const std::size_t n = t.labels.size();
  t.admissible.masks[static_cast<std::size_t>(a) * n + static_cast<std::size_t>(b)] &= allowed;
  t.admissible.masks[static_cast<std::size_t>(b) * n + static_cast<std::size_t>(a)] &=
      converse_mask(allowed);
}

// A soft rule (a <= b after orientation) with confidence c; kept sorted by (a, b).
inline void add_soft(tables& t, int a, int b, relation_mask allowed, double c) {
  if (a > b) {
    std::swap(a, b);
    allowed = converse_mask(allowed);
  }
  t.admissible.soft.push_back({a, b, allowed, c});
  std::sort(t.admissible.soft.begin(), t.admissible.soft.end(),
            [](const pair_rule& x, const pair_rule& y) {
              return std::pair{x.a, x.b} < std::pair{y.a, y.b};
            });
}

inline relation_mask bit(int k) {
  return static_cast<relation_mask>(1u << k);
}

// The cross-stream rules of the two-stream tests, between the first two labels a0, a1 of stream 0
// and b0, b1 of stream 1: a0 never overlaps or starts b0, nor they it (hard); a1 should contain b1
// (soft, 0.9); with `a0_meets_b1`, a0 should meet b1 (soft, 0.7).
inline void add_cross_stream_rules(tables& t, bool a0_meets_b1 = true) {
  const int a0 = t.streams[0].labels[0], a1 = t.streams[0].labels[1];
  const int b0 = t.streams[1].labels[0], b1 = t.streams[1].labels[1];
  add_hard(t, a0, b0,
           static_cast<relation_mask>(all_relations & ~(bit(2) | bit(9) | bit(3) | bit(10))));
  add_soft(t, a1, b1, bit(11), 0.9);
  if (a0_meets_b1) add_soft(t, a0, b1, bit(1), 0.7);
}

// Adds a level-1 composite with the given slots (label alternatives of level 0) and relations
// (row-major slots x slots; the diagonal must be equals), hull within [dmin, dmax] samples.
inline int add_composite(tables& t, const std::string& name,
                         const std::vector<std::vector<int>>& slots,
                         const std::vector<relation_mask>& relations, int dmin, int dmax) {
  if (t.levels.size() < 2) {
    level_table l1;
    l1.index = 1;
    l1.name = "level1";
    t.levels.push_back(l1);
  }
  const std::size_t old_n = t.labels.size();
  label_table cl;
  cl.name = name;
  cl.level = 1;
  cl.composite = static_cast<int>(t.composites.size());
  cl.duration.min = dmin;
  cl.duration.max = dmax;
  cl.duration.pmf.assign(static_cast<std::size_t>(dmax - dmin + 1), 1.0 / (dmax - dmin + 1));
  derive_duration(cl.duration);
  composite_table c;
  c.name = name;
  c.level = 1;
  c.label = static_cast<int>(old_n);
  for (std::size_t k = 0; k < slots.size(); ++k)
    c.slots.push_back({"s" + std::to_string(k), slots[k]});
  c.relations = relations;
  c.closed = true;
  c.duration_min = dmin;
  c.duration_max = dmax;
  t.labels.push_back(cl);
  t.levels[1].labels.push_back(c.label);
  t.composites.push_back(c);
  const std::size_t n = t.labels.size();
  std::vector<relation_mask> masks(n * n, all_relations);
  for (std::size_t a = 0; a < old_n; ++a)
    for (std::size_t b = 0; b < old_n; ++b) masks[a * n + b] = t.admissible.masks[a * old_n + b];
  t.admissible.masks = masks;
  return c.label;
}

// Random evidence: T rows of label_count() natural-log likelihoods.
inline std::vector<std::vector<double>> random_evidence(std::mt19937_64& rng, const tables& t,
                                                        int T, double spread = 2.0) {
  std::normal_distribution<double> g(0.0, spread);
  std::vector<std::vector<double>> ev(static_cast<std::size_t>(T),
                                      std::vector<double>(t.label_count()));
  for (auto& row : ev)
    for (auto& x : row) x = g(rng) - 3.0;
  return ev;
}

}  // namespace filter_test
