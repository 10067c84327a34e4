// Pass: composites' slots (named, holding labels of the level below) and constraints between them.
#include <fmt/format.h>

#include <algorithm>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

using slot_names = std::map<std::string, int, std::less<>>;

// One slot `name: a | b;` into cm.slots, unless its name is taken in the composite.
void read_slot(context& cx, const ast::composite& c, composite_model& cm, slot_names& slot_index,
               const ast::slot& s) {
  if (is_reserved(s.name.name)) {
    cx.error("E0108", s.name.where,
             fmt::format("'{}' is a reserved word and cannot name a slot; choose another name", s.name.name));
  }
  if (auto label = cx.label_index.find(s.name.name); label != cx.label_index.end()) {
    auto& d = cx.error("E0305", s.name.where,
                       fmt::format("slot name '{}' is also a label name; give the slot its own short name, e.g. "
                                   "'{}1: {};'",
                                   s.name.name, s.name.name.substr(0, 1), s.name.name));
    context::note(d, cx.m.labels[label->second].where, "the label is declared here");
  }
  auto [it, fresh] = slot_index.try_emplace(s.name.name, static_cast<int>(cm.slots.size()));
  if (!fresh) {
    auto& d = cx.error("E0304", s.name.where,
                       fmt::format("slot '{}' is declared twice in composite '{}'", s.name.name, c.name.name));
    context::note(d, cm.slots[it->second].where, "first declared here");
    return;
  }
  slot_model sm{.name = s.name.name, .labels = {}, .where = s.name.where};
  for (const auto& lab : s.labels) {
    auto lt = cx.label_index.find(lab.name);
    if (lt == cx.label_index.end()) {
      cx.error("E0302", lab.where,
               fmt::format("unknown label '{}'{}", lab.name,
                           suggestion(lab.name, label_names_of_level(cx, cm.level - 1))));
      continue;
    }
    const auto& target = cx.m.labels[lt->second];
    if (target.level != cm.level - 1) {
      auto& d = cx.error("E0303", lab.where,
                         fmt::format("slot '{}' of level-{} composite '{}' must hold a label of level {}, but "
                                     "'{}' is on level {}",
                                     s.name.name, cm.level, c.name.name, cm.level - 1, lab.name, target.level));
      context::note(d, target.where, fmt::format("'{}' is declared here", lab.name));
      continue;
    }
    if (std::find(sm.labels.begin(), sm.labels.end(), lt->second) == sm.labels.end()) sm.labels.push_back(lt->second);
  }
  cm.slots.push_back(std::move(sm));
}

// The slot a constraint names, or -1 after reporting E0306.
int find_slot(context& cx, const ast::composite& c, const composite_model& cm, const slot_names& slot_index,
              const ast::ident& id) {
  auto it = slot_index.find(id.name);
  if (it != slot_index.end()) return it->second;
  std::vector<std::string> names;
  for (const auto& s : cm.slots) names.push_back(s.name);
  std::string hint = suggestion(id.name, names);
  auto& d = cx.error("E0306", id.where, fmt::format("'{}' is not a slot of composite '{}'{}", id.name, c.name.name, hint));
  if (cx.label_index.contains(id.name) && hint.empty()) {
    context::hint(d, "constraints relate slots, not labels: declare a slot such as 'x: " + id.name +
                         ";' and constrain 'x'");
  }
  return -1;
}

// One constraint `a R b;` between two different slots into cm.constraints.
void read_constraint(context& cx, const ast::composite& c, composite_model& cm, const slot_names& slot_index,
                     const ast::constraint& k) {
  int a = find_slot(cx, c, cm, slot_index, k.left);
  int b = find_slot(cx, c, cm, slot_index, k.right);
  auto rel = resolve_relations(cx, k.rel);
  if (a < 0 || b < 0 || !rel) return;
  if (a == b) {
    cx.error("E0307", k.where,
             fmt::format("constraint relates slot '{}' with itself; a constraint names two different slots",
                         k.left.name));
    return;
  }
  cm.constraints.push_back({a, b, *rel, k.where});
}

// All slots first (a constraint may name a slot declared after it), then the constraints.
void read_composite(context& cx, const ast::composite& c, composite_model& cm) {
  slot_names slot_index;
  for (const auto& ci : c.items)
    if (const auto* s = std::get_if<ast::slot>(&ci)) read_slot(cx, c, cm, slot_index, *s);
  if (cm.slots.empty()) {
    cx.error("E0308", c.name.where,
             fmt::format("composite '{}' has no slots; add its children, e.g. 'r: reach;'", c.name.name));
  }
  for (const auto& ci : c.items)
    if (const auto* k = std::get_if<ast::constraint>(&ci)) read_constraint(cx, c, cm, slot_index, *k);
}

}  // namespace

void check_composites(context& cx) {
  for (const auto* l : items_of<ast::level>(cx.task)) {
    for (const auto& li : l->items) {
      const auto* c = std::get_if<ast::composite>(&li);
      if (!c) continue;
      if (composite_model* cm = model_of(cx, *c)) read_composite(cx, *c, *cm);
    }
  }
}

}  // namespace maherp::compiler::detail
