// The front end on one document version, and the index of its names from the syntax tree.
#include "maherp/lsp/analysis.hpp"

#include <algorithm>
#include <set>
#include <unordered_map>

#include "maherp/grammar/parser.hpp"

namespace maherp::lsp {

namespace ast = grammar::ast;

namespace {

struct indexer {
  std::vector<occurrence>& out;
  std::set<std::string> relation_sets;

  void add(symbol_kind k, std::string key, const ast::ident& id, bool def) {
    if (id.name.empty() || id.where.end <= id.where.begin)
      return;  // a name the parser recovered without
    out.push_back({k, std::move(key), id.name, id.where, def});
  }
  void label_ref(const ast::ident& id) { add(symbol_kind::label, "label:" + id.name, id, false); }
  void relations(const ast::relations& r) {
    for (const auto& a : r.atoms)
      if (relation_sets.count(a.name.name))
        add(symbol_kind::relation_set, "relation:" + a.name.name, a.name, false);
  }
  void rule(const ast::rule& r) {
    if (r.kind == ast::pair_kind::labels) {
      label_ref(r.first);
      label_ref(r.second);
    }
    relations(r.rel);
  }

  void task(const ast::task& t) {
    add(symbol_kind::task, "task:" + t.name.name, t.name, true);
    for (const auto& item : t.items)
      if (auto* rs = std::get_if<ast::relation_set>(&item)) relation_sets.insert(rs->name.name);
    for (const auto& item : t.items) std::visit([&](const auto& x) { this->item(x); }, item);
  }

  void item(const ast::sampling&) {}
  void item(const ast::observation&) {}
  void item(const ast::streams& s) {
    for (const auto& n : s.names) add(symbol_kind::stream, "stream:" + n.name, n, true);
  }
  void item(const ast::relation_set& r) {
    add(symbol_kind::relation_set, "relation:" + r.name.name, r.name, true);
    relations(r.value);
  }
  void item(const ast::level& l) {
    add(symbol_kind::level, "level:" + l.name.name, l.name, true);
    for (const auto& li : l.items) {
      if (auto* d = std::get_if<ast::label_decl>(&li)) {
        for (const auto& n : d->names) add(symbol_kind::label, "label:" + n.name, n, true);
        if (d->stream) add(symbol_kind::stream, "stream:" + d->stream->name, *d->stream, false);
      } else if (auto* c = std::get_if<ast::composite>(&li)) {
        add(symbol_kind::composite, "label:" + c->name.name, c->name, true);
        const std::string slot_prefix = "slot:" + c->name.name + ":";
        for (const auto& ci : c->items) {
          if (auto* s = std::get_if<ast::slot>(&ci)) {
            add(symbol_kind::slot, slot_prefix + s->name.name, s->name, true);
            for (const auto& lab : s->labels) label_ref(lab);
          } else if (auto* k = std::get_if<ast::constraint>(&ci)) {
            add(symbol_kind::slot, slot_prefix + k->left.name, k->left, false);
            relations(k->rel);
            add(symbol_kind::slot, slot_prefix + k->right.name, k->right, false);
          }
        }
      } else if (auto* comp = std::get_if<ast::composition>(&li)) {
        for (const auto& r : comp->rules) rule(r);
      }
    }
  }
  void item(const ast::admissible& a) {
    for (const auto& r : a.rules) rule(r);
  }
  void item(const ast::transitions& t) {
    if (t.stream) add(symbol_kind::stream, "stream:" + t.stream->name, *t.stream, false);
    for (const auto& row : t.rows) {
      if (!row.is_initial) label_ref(row.from);
      for (const auto& tg : row.targets)
        if (!tg.is_end) label_ref(tg.label);
    }
  }
  void item(const ast::predictors& p) {
    for (const auto& pr : p.items)
      for (const auto& l : pr.labels) label_ref(l);
  }
};

}  // namespace

const occurrence* document_analysis::at(std::uint32_t offset) const {
  for (const auto& o : occurrences)
    if (o.where.begin <= offset && offset <= o.where.end) return &o;
  return nullptr;
}

std::vector<const occurrence*> document_analysis::with_key(const std::string& key) const {
  std::vector<const occurrence*> out;
  for (const auto& o : occurrences)
    if (o.key == key) out.push_back(&o);
  return out;
}

const occurrence* document_analysis::definition_of(const std::string& key) const {
  for (const auto& o : occurrences)
    if (o.key == key && o.definition) return &o;
  return nullptr;
}

std::shared_ptr<const document_analysis> analyse(std::string uri, std::int64_t version,
                                                 std::string text, const analysis_options& opts) {
  auto a = std::make_shared<document_analysis>();
  a->uri = std::move(uri);
  a->version = version;
  a->consistency = opts.consistency;
  a->src = &a->sources.add(a->uri, std::move(text));
  a->lines = line_index(a->src->text());
  grammar::diagnostic_sink sink;
  compiler::check_options co;
  co.task_dir = opts.task_dir;
  co.consistency = opts.consistency;
  co.budget = opts.budget;
  co.cancel = opts.cancel;
  auto r = compiler::parse_and_check(*a->src, sink, co);
  a->tree = std::move(r.tree);
  a->checked = std::move(r.checked);
  a->diagnostics = sink.sorted();
  a->suppressed = sink.suppressed();
  if (a->tree.root) {
    indexer ix{a->occurrences, {}};
    ix.task(*a->tree.root);
    // A reference takes the kind of what it names: a slot's alternative may be a composite.
    std::unordered_map<std::string, symbol_kind> defined;
    for (const auto& o : a->occurrences)
      if (o.definition) defined.emplace(o.key, o.kind);
    for (auto& o : a->occurrences) {
      if (o.definition || o.kind != symbol_kind::label) continue;
      if (auto it = defined.find(o.key); it != defined.end()) o.kind = it->second;
    }
    std::stable_sort(
        a->occurrences.begin(), a->occurrences.end(),
        [](const occurrence& x, const occurrence& y) { return x.where.begin < y.where.begin; });
  }
  return a;
}

bool needs_consistency(const document_analysis& a) {
  if (!a.checked) return false;
  for (const auto& d : a.diagnostics)
    if (d.level == grammar::severity::error) return false;
  return !a.checked->composites.empty();
}

}  // namespace maherp::lsp
