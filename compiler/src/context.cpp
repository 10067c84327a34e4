// The look-ups and readers that several of the checker's passes share (declared in context.hpp).
#include "context.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace maherp::compiler::detail {

namespace {

constexpr std::string_view reserved_words[] = {
    "task",        "sampling",   "streams",  "observation", "relation", "level",   "label",      "composite",
    "composition", "admissible", "transitions", "predictors", "motion", "classifier", "for",     "on",
    "duration",    "within",     "confidence", "initial",   "same",     "other",   "stream",     "any",
    "window",      "horizon",    "Hz",       "s",           "ms",       "samples", "end",        "before",
    "meets",       "overlaps",   "starts",   "during",      "finishes", "equals",  "after",      "met_by",
    "overlapped_by", "started_by", "contains", "finished_by"};

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

bool is_reserved(std::string_view name) {
  return std::find(std::begin(reserved_words), std::end(reserved_words), name) != std::end(reserved_words);
}

std::string suggestion(std::string_view name, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  std::size_t best = limit + 1;
  std::string pick;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(name, c);
    if (d < best || (d == best && c < pick)) {
      best = d;
      pick = c;
    }
  }
  return best <= limit ? fmt::format("; did you mean '{}'?", pick) : std::string();
}

std::optional<double> seconds(context& cx, const ast::time& t, const char* what) {
  if (!std::isfinite(t.amount.value)) {
    cx.error("E0110", t.amount.where,
             fmt::format("the number '{}' is out of range; write a finite number of a sensible size", t.amount.text));
    return std::nullopt;
  }
  switch (t.unit) {
    case ast::time_unit::seconds: return t.amount.value;
    case ast::time_unit::milliseconds: return t.amount.value * 1e-3;
    case ast::time_unit::samples:
      if (!cx.have_dt) return std::nullopt;  // reported once: the sampling is missing
      return t.amount.value * cx.m.dt;
    case ast::time_unit::hertz:
      cx.error("E0104", t.where,
               fmt::format("{} needs a time unit (s, ms or samples), not Hz; write e.g. '{} ms'", what,
                           t.amount.text));
      return std::nullopt;
    case ast::time_unit::none:
      if (t.unit_word) {
        cx.error("E0104", t.unit_word->where,
                 fmt::format("unknown unit '{}' in {}; write s, ms or samples, e.g. '{} s'", t.unit_word->name, what,
                             t.amount.text));
      } else {
        cx.error("E0104", t.where,
                 fmt::format("missing unit: {} needs one, e.g. '{} s', '{} ms' or '{} samples'", what, t.amount.text,
                             t.amount.text, t.amount.text));
      }
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<relation> resolve_relations(context& cx, const ast::relations& r) {
  relation out;
  bool ok = true;
  for (const auto& atom : r.atoms) {
    const std::string& n = atom.name.name;
    if (n == "any") {
      out |= relation::universal();
      continue;
    }
    auto b = allen::parse_basic(n);
    if (b && allen::long_name(*b) == n) {
      out |= relation(*b);
      continue;
    }
    auto it = cx.relation_sets.find(n);
    if (it != cx.relation_sets.end()) {
      auto& e = it->second;
      if (e.resolving) {
        cx.error("E0311", atom.name.where, fmt::format("relation set '{}' is defined in terms of itself", n));
        ok = false;
        continue;
      }
      if (!e.value) {
        e.resolving = true;
        e.value = resolve_relations(cx, e.decl->value);
        e.resolving = false;
        if (!e.value) e.value = relation::universal();  // already reported; avoid cascades
      }
      out |= *e.value;
      continue;
    }
    std::vector<std::string> names;
    for (int k = 0; k < allen::basic_count; ++k) names.emplace_back(allen::long_name(static_cast<allen::basic>(k)));
    for (const auto& [sn, _] : cx.relation_sets) names.push_back(sn);
    cx.error("E0309", atom.name.where,
             fmt::format("unknown relation '{}'{}", n,
                         suggestion(n, names).empty()
                             ? std::string("; use one of the 13 Allen relations, 'any', or a declared relation set")
                             : suggestion(n, names)));
    ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

void reserved_check(context& cx, const ast::ident& id, const char* what) {
  if (is_reserved(id.name)) {
    cx.error("E0108", id.where,
             fmt::format("'{}' is a reserved word and cannot name a {}; choose another name, e.g. '{}_'", id.name, what,
                         id.name));
  }
}

std::vector<std::string> stream_names(const context& cx) {
  std::vector<std::string> out;
  for (const auto& s : cx.m.streams) out.push_back(s.name);
  return out;
}

std::vector<std::string> label_names(const context& cx) {
  std::vector<std::string> out;
  for (const auto& l : cx.m.labels) out.push_back(l.name);
  return out;
}

std::vector<std::string> label_names_of_level(const context& cx, int level) {
  std::vector<std::string> out;
  for (const auto& l : cx.m.labels)
    if (l.level == level) out.push_back(l.name);
  return out;
}

int find_stream(context& cx, const ast::ident& name, const char* code) {
  auto it = cx.stream_index.find(name.name);
  if (it != cx.stream_index.end()) return it->second;
  std::vector<std::string> names = stream_names(cx);
  auto& d = cx.error(code, name.where, fmt::format("unknown stream '{}'{}", name.name, suggestion(name.name, names)));
  context::hint(d, fmt::format("declared streams: {}", fmt::join(names, ", ")));
  return -1;
}

composite_model* model_of(context& cx, const ast::composite& c) {
  auto it = cx.label_index.find(c.name.name);
  if (it == cx.label_index.end()) return nullptr;
  const auto& lab = cx.m.labels[it->second];
  if (lab.where != c.name.where || lab.composite < 0) return nullptr;
  return &cx.m.composites[lab.composite];
}

}  // namespace maherp::compiler::detail
