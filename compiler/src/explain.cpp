// The explanation of a checked model's composites (see explain.hpp).
#include "maherp/compiler/explain.hpp"

#include "maherp/compiler/allen/composite.hpp"
#include "maherp/compiler/consistency.hpp"

namespace maherp::compiler {
namespace {

// The label a witness slot takes: the first alternative whose duration support holds the
// witness's duration (the search placed it within the hull of all alternatives).
std::string witness_label(const model& m, const slot_model& s, long duration) {
  for (int l : s.labels) {
    const auto& d = m.labels[static_cast<std::size_t>(l)].duration;
    if (duration >= d.min && (d.max == 0 || duration <= d.max)) {
      return m.labels[static_cast<std::size_t>(l)].name;
    }
  }
  return s.labels.empty() ? std::string("?")
                          : m.labels[static_cast<std::size_t>(s.labels.front())].name;
}

composite_explanation explain_composite(const model& m, int index,
                                        const grammar::source_file& src) {
  const composite_model& c = m.composites[static_cast<std::size_t>(index)];
  composite_explanation e;
  e.name = c.name;
  e.level = c.level;
  e.consistent = c.consistent;
  const std::size_t n = c.slots.size();
  for (const auto& s : c.slots) {
    explained_slot es{s.name, {}};
    for (int l : s.labels) es.labels.push_back(m.labels[static_cast<std::size_t>(l)].name);
    e.slots.push_back(std::move(es));
  }
  if (!c.closed.empty()) {
    e.relations.reserve(n * n);
    for (auto mask : c.closed) e.relations.push_back(allen::relation{mask});
  }
  std::vector<declaration_source> decls;
  const auto problem = composite_problem_of(m, index, src, decls);
  for (const auto& im : allen::implied_relations(problem)) {
    e.implied.push_back({static_cast<std::size_t>(im.from), static_cast<std::size_t>(im.to),
                         im.written, im.closed});
  }
  for (std::size_t i = 0; i < c.witness.size(); ++i) {
    auto [s, end] = c.witness[i];
    e.witness.push_back({c.slots[i].name, witness_label(m, c.slots[i], end - s), s, end});
  }
  for (std::size_t i = 0; i + 1 < c.witness.size(); ++i) {
    const auto& a = c.witness[i];
    const auto& b = c.witness[i + 1];
    e.witness_relations.push_back(
        {allen::relation_between(a.first, a.second, b.first, b.second),
         c.closed.empty() ? allen::relation{} : allen::relation{c.closed[i * n + i + 1]}});
  }
  e.hull_min = c.hull_min;
  if (c.hull_max > 0) e.hull_max = c.hull_max;
  return e;
}

}  // namespace

explain_result explain(const model& m, const grammar::source_file& src, std::string_view only) {
  explain_result r;
  explanation x;
  x.task = m.task;
  x.dt = m.dt;
  for (std::size_t i = 0; i < m.composites.size(); ++i) {
    if (only.empty() || m.composites[i].name == only) {
      x.composites.push_back(explain_composite(m, static_cast<int>(i), src));
    }
  }
  if (!only.empty() && x.composites.empty()) {
    std::string names;
    for (const auto& c : m.composites) names += (names.empty() ? "" : ", ") + c.name;
    r.error = "task '" + m.task + "' has no composite '" + std::string(only) + "'" +
              (names.empty() ? std::string() : " (composites: " + names + ")");
    return r;
  }
  r.value = std::move(x);
  return r;
}

}  // namespace maherp::compiler
