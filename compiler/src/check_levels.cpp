// Pass: levels (numbered from 0 without gaps) and the labels and composites they declare.
#include <fmt/format.h>

#include "context.hpp"

namespace maherp::compiler::detail {

namespace {

using levels_by_number = std::map<long, const ast::level*>;

// Each level's number and name, declared once; the valid levels by number.
levels_by_number number_levels(context& cx, const std::vector<const ast::level*>& levels) {
  levels_by_number by_number;
  std::map<std::string, const ast::level*, std::less<>> by_name;
  for (const auto* l : levels) {
    reserved_check(cx, l->name, "level");
    if (!l->index.is_integer() || l->index.value < 0 || l->index.value > 1000) {
      cx.error("E0209", l->index.where,
               fmt::format("level number '{}' must be a whole number from 0, e.g. 'level 0 movement {{'", l->index.text));
      continue;
    }
    auto n = static_cast<long>(l->index.value);
    auto [it, fresh] = by_number.try_emplace(n, l);
    if (!fresh) {
      auto& d = cx.error("E0202", l->index.where, fmt::format("level {} is declared twice", n));
      context::note(d, it->second->where, "first declared here");
      continue;
    }
    auto [jt, fresh_name] = by_name.try_emplace(l->name.name, l);
    if (!fresh_name) {
      auto& d = cx.error("E0203", l->name.where, fmt::format("level name '{}' is used twice", l->name.name));
      context::note(d, jt->second->name.where, "first used here");
    }
  }
  return by_number;
}

// Levels are 0, 1, 2, ...: reports the first missing number.
void check_numbering(context& cx, const levels_by_number& by_number) {
  long expected = 0;
  for (const auto& [n, l] : by_number) {
    if (n != expected) {
      cx.error("E0201", l->index.where,
               fmt::format("levels are numbered from 0 without gaps: level {} is missing before level {}", expected, n));
      return;
    }
    ++expected;
  }
}

// Adds a label or composite name to the task's one namespace; its index, or -1 for a duplicate.
int declare_name(context& cx, const ast::ident& id, const char* what, long level) {
  reserved_check(cx, id, what);
  auto [it, fresh] = cx.label_index.try_emplace(id.name, static_cast<int>(cx.m.labels.size()));
  if (!fresh) {
    auto& d = cx.error("E0206", id.where,
                       fmt::format("'{}' is already declared; label and composite names are unique in a task", id.name));
    context::note(d, cx.m.labels[it->second].where, "first declared here");
    return -1;
  }
  label_model lab;
  lab.name = id.name;
  lab.level = static_cast<int>(level);
  lab.where = id.where;
  cx.m.labels.push_back(lab);
  return it->second;
}

// `label a, b on STREAM ...;` of level 0: the labels, each on its stream.
void declare_labels(context& cx, long level, const ast::label_decl& d) {
  if (level != 0) {
    cx.error("E0204", d.where, fmt::format("level {} holds composites; labels (movements) belong to level 0", level));
    return;
  }
  int stream = -1;
  if (d.stream) {
    stream = find_stream(cx, *d.stream, "E0207");
  } else if (cx.m.streams.size() == 1) {
    stream = 0;
  } else {
    cx.error("E0208", d.where,
             fmt::format("the task has {} streams: say which one the label is on, e.g. 'label {} on {};'",
                         cx.m.streams.size(), d.names[0].name, cx.m.streams[0].name));
  }
  for (const auto& id : d.names) {
    int idx = declare_name(cx, id, "label", level);
    if (idx < 0) continue;
    cx.m.labels[idx].stream = stream;
    if (stream >= 0) cx.m.streams[stream].labels.push_back(idx);
  }
}

// `composite NAME { ... }` of level 1 or above: its label and an empty model the later passes fill.
void declare_composite(context& cx, long level, const ast::composite& c) {
  if (level == 0) {
    cx.error("E0205", c.name.where, "level 0 holds only labels (movements); put composites in level 1 or above");
    return;
  }
  int idx = declare_name(cx, c.name, "composite", level);
  if (idx < 0) return;
  composite_model cm;
  cm.name = c.name.name;
  cm.level = static_cast<int>(level);
  cm.label = idx;
  cm.where = c.name.where;
  cx.m.labels[idx].composite = static_cast<int>(cx.m.composites.size());
  cx.m.composites.push_back(cm);
}

}  // namespace

void check_levels(context& cx) {
  auto levels = items_of<ast::level>(cx.task);
  const levels_by_number by_number = number_levels(cx, levels);
  if (levels.empty()) {
    cx.error("E0211", cx.task.name.where,
             fmt::format("task '{}' declares no level; add 'level 0 NAME {{ label ...; }}' with its movements",
                         cx.task.name.name));
    return;
  }
  check_numbering(cx, by_number);

  // Declare labels and composites level by level so that indices follow level order.
  for (const auto& [n, l] : by_number) {
    cx.m.levels.push_back(level_model{.index = static_cast<int>(n), .name = l->name.name, .where = l->where, .composition = {}});
    for (const auto& item : l->items) {
      if (const auto* d = std::get_if<ast::label_decl>(&item)) {
        declare_labels(cx, n, *d);
      } else if (const auto* c = std::get_if<ast::composite>(&item)) {
        declare_composite(cx, n, *c);
      } else if (const auto* k = std::get_if<ast::composition>(&item); k && n == 0) {
        cx.error("E0205", k->where,
                 "level 0 holds only labels (movements); composition tables belong to level 1 or above");
      }
    }
  }
}

}  // namespace maherp::compiler::detail
