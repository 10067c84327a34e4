// Hover, navigation, rename, outline, folding, completion, formatting and semantic tokens over one
// analysed document.
#include "maherp/lsp/features.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "maherp/compiler/lower.hpp"
#include "maherp/grammar/format.hpp"
#include "maherp/grammar/parser.hpp"

namespace maherp::lsp {

using nlohmann::json;
namespace ast = grammar::ast;

json to_json(const position& p) {
  return {{"line", p.line}, {"character", p.character}};
}

json range_of(const document_analysis& a, grammar::span s) {
  return {{"start", to_json(a.lines.to_position(s.begin))},
          {"end", to_json(a.lines.to_position(s.end))}};
}

namespace {

json location(const document_analysis& a, grammar::span s) {
  return {{"uri", a.uri}, {"range", range_of(a, s)}};
}

std::string num(double v) {
  return fmt::format("{:.4g}", v);
}

// One line of block characters, one per bin of the pmf (at most `width` bins), scaled to the
// largest bin: a bin with no mass is a space.
std::string sparkline(const std::vector<double>& pmf, std::size_t width = 32) {
  if (pmf.empty()) return {};
  const std::size_t n = pmf.size();
  const std::size_t bins = std::min(width, n);
  std::vector<double> mass(bins, 0.0);
  for (std::size_t i = 0; i < n; ++i) mass[i * bins / n] += pmf[i];
  double top = *std::max_element(mass.begin(), mass.end());
  static const char* const blocks[] = {"▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"};
  std::string out;
  for (double m : mass) {
    if (m <= 0 || top <= 0) {
      out += ' ';
      continue;
    }
    auto k = static_cast<int>(std::lround(m / top * 7.0));
    out += blocks[std::clamp(k, 0, 7)];
  }
  return out;
}

const compiler::level_model* level_of(const compiler::model& m, int index) {
  for (const auto& l : m.levels)
    if (l.index == index) return &l;
  return nullptr;
}

std::string level_text(const compiler::model& m, int index) {
  const auto* l = level_of(m, index);
  return l ? fmt::format("level {} `{}`", index, l->name) : fmt::format("level {}", index);
}

// The relation a named set stands for, resolved through nested sets; nullopt for an unknown name
// or a cycle (both reported by the checker).
std::optional<allen::relation> resolve_relations(
    const std::map<std::string, const ast::relations*>& sets, const ast::relations& r, int depth);

std::optional<allen::relation> resolve_atom(
    const std::map<std::string, const ast::relations*>& sets, const std::string& name, int depth) {
  if (name == "any") return allen::relation::universal();
  if (auto it = sets.find(name); it != sets.end()) {
    if (depth > 32) return std::nullopt;
    return resolve_relations(sets, *it->second, depth + 1);
  }
  if (is_relation_name(name))
    if (auto b = allen::parse_basic(name)) return allen::relation{*b};
  return std::nullopt;
}

std::optional<allen::relation> resolve_relations(
    const std::map<std::string, const ast::relations*>& sets, const ast::relations& r, int depth) {
  allen::relation out;
  for (const auto& a : r.atoms) {
    auto x = resolve_atom(sets, a.name.name, depth);
    if (!x) return std::nullopt;
    out |= *x;
  }
  return out;
}

std::map<std::string, const ast::relations*> relation_sets_of(const document_analysis& a) {
  std::map<std::string, const ast::relations*> sets;
  if (!a.tree.root) return sets;
  for (const auto& item : a.tree.root->items)
    if (auto* rs = std::get_if<ast::relation_set>(&item)) sets.emplace(rs->name.name, &rs->value);
  return sets;
}

std::string basic_list(allen::relation r) {
  std::string out;
  for (int k = 0; k < allen::basic_count; ++k) {
    auto b = static_cast<allen::basic>(k);
    if (!r.contains(b)) continue;
    if (!out.empty()) out += ", ";
    out += std::string(allen::long_name(b));
  }
  return out.empty() ? "none" : out;
}

// What each basic relation means, from interval X to interval Y.
const char* relation_meaning(std::string_view name) {
  static const std::map<std::string_view, const char*> m = {
      {"before", "X ends before Y starts, with a gap"},
      {"meets", "X ends exactly where Y starts"},
      {"overlaps", "X starts first and ends inside Y"},
      {"starts", "X and Y start together, X ends first"},
      {"during", "X lies strictly inside Y"},
      {"finishes", "X and Y end together, X starts later"},
      {"equals", "X and Y start and end together"},
      {"after", "X starts after Y ends, with a gap (converse of before)"},
      {"met_by", "X starts exactly where Y ends (converse of meets)"},
      {"overlapped_by", "converse of overlaps"},
      {"started_by", "converse of starts"},
      {"contains", "Y lies strictly inside X (converse of during)"},
      {"finished_by", "converse of finishes"},
      {"any", "every one of the 13 basic relations"}};
  auto it = m.find(name);
  return it == m.end() ? nullptr : it->second;
}

std::string label_hover(const document_analysis& a, const occurrence& o) {
  if (!a.checked) return fmt::format("label `{}`", o.name);
  const auto& m = *a.checked;
  auto li = m.find_label(o.name);
  if (!li) return fmt::format("label `{}`", o.name);
  const auto& l = m.labels[static_cast<std::size_t>(*li)];
  std::string out = fmt::format("label `{}` · {}", l.name, level_text(m, l.level));
  if (l.stream >= 0 && l.stream < static_cast<int>(m.streams.size()))
    out += fmt::format(" · stream `{}`", m.streams[static_cast<std::size_t>(l.stream)].name);
  const auto& d = l.duration;
  if (!d.pmf.empty()) {
    double mean = 0;
    for (std::size_t i = 0; i < d.pmf.size(); ++i)
      mean += static_cast<double>(d.min + static_cast<int>(i)) * d.pmf[i];
    out += fmt::format(
        "\n\nduration {}\n\nmean {} s · support [{}, {}] samples = [{} s, {} s]\n\n`{}`",
        d.description, num(mean * m.dt), d.min, d.max, num(d.min * m.dt), num(d.max * m.dt),
        sparkline(d.pmf));
  }
  return out;
}

std::string composite_hover(const document_analysis& a, const document_analysis* full,
                            const occurrence& o) {
  // The propagated matrix comes from the consistency analysis of the same version.
  const document_analysis& src = full && full->checked ? *full : a;
  if (!src.checked) return fmt::format("composite `{}`", o.name);
  const auto& m = *src.checked;
  const compiler::composite_model* c = nullptr;
  for (const auto& x : m.composites)
    if (x.name == o.name) c = &x;
  if (!c) return fmt::format("composite `{}`", o.name);
  std::string out =
      fmt::format("composite `{}` · {}\n\nslots:\n", c->name, level_text(m, c->level));
  for (const auto& s : c->slots) {
    std::string labels;
    for (int l : s.labels) {
      if (!labels.empty()) labels += " | ";
      labels += m.labels[static_cast<std::size_t>(l)].name;
    }
    out += fmt::format("- `{}`: {}\n", s.name, labels);
  }
  const std::size_t n = c->slots.size();
  std::vector<allen::relation> matrix;
  std::string title;
  if (&src == full && c->consistent && c->closed.size() == n * n) {
    for (auto mask : c->closed) matrix.emplace_back(mask);
    title = "relations after propagation (row to column)";
  } else if (&src == full && !c->consistent) {
    return out + "\nnot consistent, or not decided within the search budget (see the diagnostics)";
  } else {
    matrix = compiler::written_relations(m, *c);
    title = "relations as written (the consistency pass has not finished)";
  }
  if (n == 0 || matrix.size() != n * n) return out;
  out += "\n" + title + ":\n\n|   |";
  for (const auto& s : c->slots) out += fmt::format(" {} |", s.name);
  out += "\n|---|";
  for (std::size_t j = 0; j < n; ++j) out += "---|";
  out += "\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += fmt::format("| **{}** |", c->slots[i].name);
    // Members joined by commas: a '|' would end the table cell.
    for (std::size_t j = 0; j < n; ++j) {
      std::string members = allen::to_string(matrix[i * n + j]);
      for (auto p = members.find(" | "); p != std::string::npos; p = members.find(" | "))
        members.replace(p, 3, ", ");
      out += fmt::format(" {} |", members);
    }
    out += "\n";
  }
  if (&src == full && c->consistent)
    out += fmt::format("\nhull {} to {} samples", c->hull_min,
                       c->hull_max > 0 ? std::to_string(c->hull_max) : std::string("unbounded"));
  return out;
}

std::string relation_set_hover(const document_analysis& a, const occurrence& o) {
  auto sets = relation_sets_of(a);
  auto it = sets.find(o.name);
  if (it == sets.end()) return fmt::format("relation set `{}`", o.name);
  auto r = resolve_relations(sets, *it->second, 0);
  if (!r) return fmt::format("relation set `{}` (names an unknown relation or itself)", o.name);
  return fmt::format("relation set `{}`: {} of the 13 basic relations\n\n{}", o.name, r->size(),
                     basic_list(*r));
}

std::string stream_hover(const document_analysis& a, const occurrence& o) {
  std::string out = fmt::format("stream `{}`", o.name);
  if (!a.checked) return out;
  for (const auto& s : a.checked->streams) {
    if (s.name != o.name) continue;
    std::string labels;
    for (int l : s.labels)
      labels += (labels.empty() ? "" : ", ") + a.checked->labels[static_cast<std::size_t>(l)].name;
    out += fmt::format("\n\nlevel-0 labels: {}", labels.empty() ? "none" : labels);
  }
  return out;
}

std::string slot_hover(const document_analysis& a, const occurrence& o) {
  // key: slot:COMPOSITE:NAME
  auto colon = o.key.find(':', 5);
  std::string composite = o.key.substr(5, colon - 5);
  std::string out = fmt::format("slot `{}` of composite `{}`", o.name, composite);
  if (!a.checked) return out;
  for (const auto& c : a.checked->composites) {
    if (c.name != composite) continue;
    for (const auto& s : c.slots) {
      if (s.name != o.name) continue;
      std::string labels;
      for (int l : s.labels)
        labels +=
            (labels.empty() ? "" : " | ") + a.checked->labels[static_cast<std::size_t>(l)].name;
      out += fmt::format(": {}", labels);
    }
  }
  return out;
}

std::string level_hover(const document_analysis& a, const occurrence& o) {
  std::string out = fmt::format("level `{}`", o.name);
  if (!a.checked) return out;
  for (const auto& l : a.checked->levels) {
    if (l.name != o.name) continue;
    std::string names;
    for (const auto& lab : a.checked->labels)
      if (lab.level == l.index) names += (names.empty() ? "" : ", ") + lab.name;
    out = fmt::format("level {} `{}`\n\n{}", l.index, l.name, names.empty() ? "no labels" : names);
  }
  return out;
}

// The identifier under `offset` (or ending at it), as a token.
std::optional<token> word_at(const document_analysis& a, std::uint32_t offset) {
  const std::string& t = a.text();
  auto is_word = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  };
  std::uint32_t b = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(t.size()));
  std::uint32_t e = b;
  while (b > 0 && is_word(t[b - 1])) --b;
  while (e < t.size() && is_word(t[e])) ++e;
  if (b == e) return std::nullopt;
  return token{token_kind::identifier, b, e};
}

json markdown(const std::string& text, const document_analysis& a, grammar::span s) {
  return {{"contents", {{"kind", "markdown"}, {"value", text}}}, {"range", range_of(a, s)}};
}

}  // namespace

json diagnostics_params(const document_analysis& a) {
  json list = json::array();
  for (const auto& d : a.diagnostics) {
    json item = {{"range", range_of(a, d.where)},
                 {"severity", d.level == grammar::severity::error     ? 1
                              : d.level == grammar::severity::warning ? 2
                                                                      : 3},
                 {"code", d.code},
                 {"source", "maherp"},
                 {"message", d.message}};
    if (!d.notes.empty()) {
      json related = json::array();
      for (const auto& n : d.notes)
        related.push_back({{"location", location(a, n.has_location ? n.where : d.where)},
                           {"message", n.message}});
      item["relatedInformation"] = std::move(related);
    }
    list.push_back(std::move(item));
  }
  if (a.suppressed > 0) {
    list.push_back({{"range", range_of(a, {0, 0, 0})},
                    {"severity", 3},
                    {"source", "maherp"},
                    {"message", fmt::format("{} more errors not shown", a.suppressed)}});
  }
  return {{"uri", a.uri}, {"version", a.version}, {"diagnostics", std::move(list)}};
}

json hover(const document_analysis& a, const document_analysis* full, std::uint32_t offset) {
  const occurrence* o = a.at(offset);
  if (!o) {
    auto w = word_at(a, offset);
    if (!w) return nullptr;
    std::string word = a.text().substr(w->begin, w->end - w->begin);
    if (const char* meaning = relation_meaning(word))
      return markdown(fmt::format("relation `{}`: {}", word, meaning), a, {0, w->begin, w->end});
    return nullptr;
  }
  std::string text;
  switch (o->kind) {
    case symbol_kind::label:
      text = label_hover(a, *o);
      break;
    case symbol_kind::composite:
      text = composite_hover(a, full, *o);
      break;
    case symbol_kind::relation_set:
      text = relation_set_hover(a, *o);
      break;
    case symbol_kind::stream:
      text = stream_hover(a, *o);
      break;
    case symbol_kind::slot:
      text = slot_hover(a, *o);
      break;
    case symbol_kind::level:
      text = level_hover(a, *o);
      break;
    case symbol_kind::task:
      text = a.checked ? fmt::format("task `{}` · sampling every {} s · {} labels, {} composites",
                                     o->name, num(a.checked->dt),
                                     a.checked->labels.size() - a.checked->composites.size(),
                                     a.checked->composites.size())
                       : fmt::format("task `{}`", o->name);
      break;
  }
  return markdown(text, a, o->where);
}

json definition(const document_analysis& a, std::uint32_t offset) {
  const occurrence* o = a.at(offset);
  if (!o) return nullptr;
  const occurrence* d = a.definition_of(o->key);
  if (!d) return nullptr;
  return location(a, d->where);
}

json references(const document_analysis& a, std::uint32_t offset, bool include_declaration) {
  const occurrence* o = a.at(offset);
  if (!o) return nullptr;
  json out = json::array();
  for (const auto* r : a.with_key(o->key))
    if (include_declaration || !r->definition) out.push_back(location(a, r->where));
  return out;
}

json prepare_rename(const document_analysis& a, std::uint32_t offset) {
  const occurrence* o = a.at(offset);
  if (!o || (o->kind != symbol_kind::label && o->kind != symbol_kind::composite)) return nullptr;
  return {{"range", range_of(a, o->where)}, {"placeholder", o->name}};
}

json rename(const document_analysis& a, std::uint32_t offset, const std::string& new_name) {
  const occurrence* o = a.at(offset);
  if (!o || (o->kind != symbol_kind::label && o->kind != symbol_kind::composite))
    throw request_error(request_failed, "only a label or a composite can be renamed here");
  bool ident = !new_name.empty() && !(new_name[0] >= '0' && new_name[0] <= '9');
  for (char c : new_name)
    ident = ident && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_');
  if (!ident)
    throw request_error(invalid_params,
                        "'" + new_name + "' is not a name ([A-Za-z_][A-Za-z0-9_]*)");
  const bool reserved =
      (is_keyword(new_name) && new_name != "mean" && new_name != "sd" && new_name != "in") ||
      is_unit(new_name) || is_relation_name(new_name);
  if (reserved) throw request_error(invalid_params, "'" + new_name + "' is a reserved word");
  if (new_name != o->name) {
    for (const auto& x : a.occurrences)
      if (x.definition && x.name == new_name &&
          (x.kind == symbol_kind::label || x.kind == symbol_kind::composite ||
           x.kind == symbol_kind::slot))
        throw request_error(request_failed,
                            "'" + new_name + "' already names something in this task");
  }
  json edits = json::array();
  for (const auto* r : a.with_key(o->key))
    edits.push_back({{"range", range_of(a, r->where)}, {"newText", new_name}});
  return {{"changes", {{a.uri, std::move(edits)}}}};
}

namespace {

// LSP SymbolKind values.
enum : int {
  sk_module = 2,
  sk_namespace = 3,
  sk_class = 5,
  sk_field = 8,
  sk_enum = 10,
  sk_variable = 13,
  sk_constant = 14,
  sk_event = 24
};

json symbol(const document_analysis& a, const std::string& name, const std::string& detail,
            int kind, grammar::span range, grammar::span selection) {
  json s = {{"name", name.empty() ? std::string("?") : name},
            {"kind", kind},
            {"range", range_of(a, grammar::cover(range, selection))},
            {"selectionRange", range_of(a, selection)}};
  if (!detail.empty()) s["detail"] = detail;
  return s;
}

}  // namespace

json document_symbols(const document_analysis& a) {
  json out = json::array();
  if (!a.tree.root) return out;
  const auto& t = *a.tree.root;
  json task = symbol(a, t.name.name, "task", sk_module, t.where, t.name.where);
  json children = json::array();
  for (const auto& item : t.items) {
    if (auto* s = std::get_if<ast::streams>(&item)) {
      for (const auto& n : s->names)
        children.push_back(symbol(a, n.name, "stream", sk_variable, s->where, n.where));
    } else if (auto* rs = std::get_if<ast::relation_set>(&item)) {
      children.push_back(
          symbol(a, rs->name.name, "relation set", sk_enum, rs->where, rs->name.where));
    } else if (auto* l = std::get_if<ast::level>(&item)) {
      json level =
          symbol(a, l->name.name, "level " + l->index.text, sk_namespace, l->where, l->name.where);
      json items = json::array();
      for (const auto& li : l->items) {
        if (auto* d = std::get_if<ast::label_decl>(&li)) {
          for (const auto& n : d->names)
            items.push_back(symbol(a, n.name, d->stream ? "on " + d->stream->name : "label",
                                   sk_event, d->where, n.where));
        } else if (auto* c = std::get_if<ast::composite>(&li)) {
          json comp = symbol(a, c->name.name, "composite", sk_class, c->where, c->name.where);
          json slots = json::array();
          for (const auto& ci : c->items) {
            if (auto* sl = std::get_if<ast::slot>(&ci)) {
              std::string labels;
              for (const auto& x : sl->labels) labels += (labels.empty() ? "" : " | ") + x.name;
              slots.push_back(
                  symbol(a, sl->name.name, labels, sk_field, sl->where, sl->name.where));
            }
          }
          comp["children"] = std::move(slots);
          items.push_back(std::move(comp));
        }
      }
      level["children"] = std::move(items);
      children.push_back(std::move(level));
    }
  }
  task["children"] = std::move(children);
  out.push_back(std::move(task));
  return out;
}

json folding_ranges(const document_analysis& a) {
  json out = json::array();
  auto add = [&](grammar::span s, const char* kind) {
    if (s.end <= s.begin) return;
    auto b = a.lines.to_position(s.begin);
    auto e = a.lines.to_position(s.end - 1);
    // A block keeps its closing brace visible: the fold ends on the line before it.
    std::uint32_t end_line = e.line;
    if (kind == nullptr && a.text()[s.end - 1] == '}' && end_line > b.line) --end_line;
    if (end_line <= b.line) return;
    json r = {{"startLine", b.line}, {"endLine", end_line}};
    if (kind) r["kind"] = kind;
    out.push_back(std::move(r));
  };
  for (const auto& c : a.tree.comments) add(c.where, "comment");
  if (!a.tree.root) return out;
  const auto& t = *a.tree.root;
  add(t.where, nullptr);
  for (const auto& item : t.items) {
    std::visit(
        [&](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, ast::level>) {
            add(x.where, nullptr);
            for (const auto& li : x.items) {
              if (auto* c = std::get_if<ast::composite>(&li)) add(c->where, nullptr);
              if (auto* c = std::get_if<ast::composition>(&li)) add(c->where, nullptr);
            }
          } else if constexpr (std::is_same_v<T, ast::admissible> ||
                               std::is_same_v<T, ast::transitions> ||
                               std::is_same_v<T, ast::predictors>) {
            add(x.where, nullptr);
          }
        },
        item);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const json& x, const json& y) { return x["startLine"] < y["startLine"]; });
  return out;
}

json formatting(const document_analysis& a) {
  grammar::diagnostic_sink sink;
  auto tree = grammar::parse(*a.src, sink);
  if (sink.has_errors() || !tree.root) return json::array();
  std::string formatted = grammar::format(tree, *a.src);
  if (formatted == a.text()) return json::array();
  return json::array(
      {{{"range", {{"start", {{"line", 0}, {"character", 0}}}, {"end", to_json(a.lines.end())}}},
        {"newText", formatted}}});
}

}  // namespace maherp::lsp
