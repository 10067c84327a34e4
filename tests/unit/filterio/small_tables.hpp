// Hand-built tables for the filter-side tests: two streams with a few labels each, no compiler.
#pragma once

#include <string>
#include <vector>

#include "maherp/runtime/tables.hpp"

namespace maherp::filterio_test {

struct label_spec {
  std::string name;
  int stream;
  int min;
  std::vector<double> pmf;
};

// Labels in the given order (stream-local order = order of appearance); every stream's initial
// distribution and transition rows given row-major over its labels plus `end`. Admissible masks
// allow everything; add rules with forbid() and soft().
inline runtime::tables make_tables(const std::vector<std::string>& streams,
                                   const std::vector<label_spec>& labels,
                                   const std::vector<std::vector<double>>& initial,
                                   const std::vector<std::vector<double>>& transitions) {
  runtime::tables t;
  t.task = "small";
  t.dt = 0.1;
  for (const auto& s : streams) t.streams.push_back({s, {}, {}, {}});
  runtime::level_table level0;
  level0.index = 0;
  level0.name = "level0";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    runtime::label_table l;
    l.name = labels[i].name;
    l.level = 0;
    l.stream = labels[i].stream;
    l.duration.min = labels[i].min;
    l.duration.max = labels[i].min + static_cast<int>(labels[i].pmf.size()) - 1;
    l.duration.pmf = labels[i].pmf;
    runtime::derive_duration(l.duration);
    t.labels.push_back(l);
    t.streams[static_cast<std::size_t>(labels[i].stream)].labels.push_back(static_cast<int>(i));
    level0.labels.push_back(static_cast<int>(i));
  }
  t.levels.push_back(level0);
  for (std::size_t s = 0; s < streams.size(); ++s) {
    t.streams[s].initial = initial[s];
    t.streams[s].transitions = transitions[s];
  }
  t.admissible.masks.assign(labels.size() * labels.size(), runtime::all_relations);
  return t;
}

// Hard rule: the relations in `allowed` only, from a to b (and the converse from b to a).
inline void restrict(runtime::tables& t, int a, int b, runtime::relation_mask allowed) {
  const std::size_t L = t.labels.size();
  t.admissible.masks[static_cast<std::size_t>(a) * L + b] &= allowed;
  t.admissible.masks[static_cast<std::size_t>(b) * L + a] &= runtime::converse_mask(allowed);
}

// Soft rule from a to b (a < b keeps the sorted order of the soft list simple).
inline void soften(runtime::tables& t, int a, int b, runtime::relation_mask inside, double c) {
  t.admissible.soft.push_back({a, b, inside, c});
}

inline runtime::relation_mask bit(int k) { return static_cast<runtime::relation_mask>(1u << k); }

}  // namespace maherp::filterio_test
