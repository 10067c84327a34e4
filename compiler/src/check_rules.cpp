// Pass: admissible rules (any level) and each level's composition table, one rule per pair.
#include <fmt/format.h>

#include <algorithm>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

// Reads one rule of an admissible block (any level) or a composition table (labels of `child_level`).
std::optional<rule_model> read_rule(context& cx, const ast::rule& r, int child_level) {
  rule_model rm;
  rm.kind = r.kind;
  rm.where = r.where;
  bool ok = true;
  if (r.confidence) {
    double c = r.confidence->value;
    if (!(c > 0.5 && c <= 1.0)) {
      cx.error("E0402", r.confidence->where,
               fmt::format("confidence {} is outside (0.5, 1]: a soft rule needs 0.5 < c < 1, and 1 (or no confidence) "
                           "makes it hard",
                           r.confidence->text));
      ok = false;
    } else {
      rm.confidence = c;
    }
  }
  if (r.kind == ast::pair_kind::labels) {
    for (const auto* id : {&r.first, &r.second}) {
      auto it = cx.label_index.find(id->name);
      if (it == cx.label_index.end()) {
        cx.error("E0401", id->where,
                 fmt::format("unknown label '{}'{}", id->name,
                             suggestion(id->name, child_level >= 0 ? label_names_of_level(cx, child_level) : label_names(cx))));
        ok = false;
        continue;
      }
      if (child_level >= 0 && cx.m.labels[it->second].level != child_level) {
        auto& d = cx.error("E0404", id->where,
                           fmt::format("the composition table of level {} relates labels of level {}, but '{}' is on "
                                       "level {}",
                                       child_level + 1, child_level, id->name, cx.m.labels[it->second].level));
        context::note(d, cx.m.labels[it->second].where, fmt::format("'{}' is declared here", id->name));
        ok = false;
        continue;
      }
      (id == &r.first ? rm.a : rm.b) = it->second;
    }
  } else if (child_level >= 0) {
    cx.error("E0403", r.pair_where,
             "'same stream' and 'other stream' rules belong in 'admissible'; a composition table relates label pairs");
    ok = false;
  }
  auto rel = resolve_relations(cx, r.rel);
  if (!rel) ok = false;
  else rm.rel = *rel;
  if (!ok) return std::nullopt;
  return rm;
}

// The key of a rule's pair, order-free: a duplicate has the same key.
std::tuple<int, int, int> rule_key(const rule_model& r) {
  return {static_cast<int>(r.kind), std::min(r.a, r.b), std::max(r.a, r.b)};
}

void add_rules(context& cx, const std::vector<ast::rule>& rules, int child_level, std::vector<rule_model>& out) {
  for (const auto& r : rules) {
    auto rm = read_rule(cx, r, child_level);
    if (!rm) continue;
    auto dup = std::find_if(out.begin(), out.end(), [&](const rule_model& o) { return rule_key(o) == rule_key(*rm); });
    if (dup != out.end()) {
      std::string pair = rm->kind == ast::pair_kind::labels
                             ? fmt::format("'{}, {}'", cx.m.labels[rm->a].name, cx.m.labels[rm->b].name)
                         : rm->kind == ast::pair_kind::same_stream ? std::string("'same stream'")
                                                                   : std::string("'other stream'");
      auto& d = cx.error("E0405", r.pair_where,
                         fmt::format("a rule for {} is already given; merge the two into one rule", pair));
      context::note(d, dup->where, "the first rule is here");
      continue;
    }
    if (rm->kind != ast::pair_kind::labels && allen::converse(rm->rel) != rm->rel) {
      cx.warning("W0406", r.rel.where,
                 fmt::format("a '{}' rule holds for both orders of a pair, so it admits '{}' and its converse '{}'; "
                             "write '{}' to say so",
                             rm->kind == ast::pair_kind::same_stream ? "same stream" : "other stream",
                             allen::to_string(rm->rel), allen::to_string(allen::converse(rm->rel)),
                             allen::to_string(rm->rel | allen::converse(rm->rel))));
    }
    out.push_back(*rm);
  }
}

}  // namespace

void check_rules(context& cx) {
  for (const auto& item : cx.task.items) {
    if (const auto* a = std::get_if<ast::admissible>(&item)) add_rules(cx, a->rules, -1, cx.m.admissible);
    if (const auto* l = std::get_if<ast::level>(&item)) {
      auto lm = std::find_if(cx.m.levels.begin(), cx.m.levels.end(),
                             [&](const level_model& x) { return x.where == l->where; });
      if (lm == cx.m.levels.end() || lm->index == 0) continue;
      for (const auto& li : l->items)
        if (const auto* k = std::get_if<ast::composition>(&li)) add_rules(cx, k->rules, lm->index - 1, lm->composition);
    }
  }
}

}  // namespace maherp::compiler::detail
