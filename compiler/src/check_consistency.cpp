// Pass: consistency of every composite (Allen closure, complete search, metric durations), with
// minimal explanations of inconsistencies and the hull bounds that composites give the level above.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "context.hpp"
#include "maherp/compiler/consistency.hpp"

namespace maherp::compiler {

namespace {

std::string source_text(const grammar::source_file& src, span s) {
  std::string t = src.text().substr(s.begin, s.end - s.begin);
  // one line, single spaces
  std::string out;
  bool space = false;
  for (char c : t) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  if (!out.empty() && out.back() == ';') out.pop_back();
  return out;
}

// The relation the rules impose between two slots: the union over the slots' alternatives of the
// rule for each label pair (a pair without a rule admits everything).
template <typename RuleFor>
relation union_over_alternatives(const slot_model& a, const slot_model& b, RuleFor rule_for,
                                 std::vector<const rule_model*>& used) {
  relation out;
  for (int x : a.labels) {
    for (int y : b.labels) {
      bool reversed = false;
      const rule_model* r = rule_for(x, y, reversed);
      if (!r || !r->hard()) return relation::universal();
      out |= r->oriented(reversed);
      if (std::find(used.begin(), used.end(), r) == used.end()) used.push_back(r);
    }
  }
  return out;
}

const rule_model* composition_rule(const model& m, int level, int x, int y, bool& reversed) {
  if (level < 0 || level >= static_cast<int>(m.levels.size())) return nullptr;
  for (const auto& r : m.levels[level].composition) {
    if (r.a == x && r.b == y) {
      reversed = false;
      return &r;
    }
    if (r.a == y && r.b == x) {
      reversed = true;
      return &r;
    }
  }
  return nullptr;
}

allen::sample_range slot_duration(const model& m, const slot_model& s) {
  allen::sample_range r{allen::unbounded, 1};
  for (int l : s.labels) {
    const auto& lab = m.labels[l];
    std::int64_t lo = 1, hi = allen::unbounded;
    if (lab.composite >= 0) {
      const auto& c = m.composites[lab.composite];
      lo = std::max<long>(1, c.hull_min);
      hi = c.hull_max > 0 ? c.hull_max : allen::unbounded;
    } else {
      lo = lab.duration.min;
      hi = lab.duration.max;
    }
    r.lo = std::min(r.lo, lo);
    r.hi = std::max(r.hi, hi);
  }
  if (s.labels.empty()) r = {1, allen::unbounded};
  return r;
}

}  // namespace

allen::composite_problem composite_problem_of(const model& m, int index, const grammar::source_file& src,
                                              std::vector<declaration_source>& sources) {
  const composite_model& c = m.composites[index];
  allen::composite_problem p;
  p.nodes = static_cast<int>(c.slots.size());
  auto add = [&](declaration_source ds, std::vector<allen::item> items) {
    p.declarations.push_back({static_cast<int>(sources.size()), std::move(items)});
    sources.push_back(std::move(ds));
  };
  for (const auto& k : c.constraints) {
    add({declaration_source::kind::constraint, {k.where}, "'" + source_text(src, k.where) + "'"},
        {allen::relation_item{k.a, k.b, k.rel}});
  }
  for (int i = 0; i < p.nodes; ++i) {
    for (int j = i + 1; j < p.nodes; ++j) {
      const auto& a = c.slots[i];
      const auto& b = c.slots[j];
      std::vector<const rule_model*> used;
      relation comp = union_over_alternatives(
          a, b, [&](int x, int y, bool& rev) { return composition_rule(m, c.level, x, y, rev); }, used);
      if (!comp.is_universal()) {
        declaration_source ds{declaration_source::kind::composition_rule, {}, {}};
        for (const auto* r : used) ds.where.push_back(r->where);
        ds.text = fmt::format("the composition rule '{}' (for slots {} and {})", source_text(src, used[0]->where),
                              a.name, b.name);
        add(std::move(ds), {allen::relation_item{i, j, comp}});
      }
      used.clear();
      relation adm = union_over_alternatives(
          a, b, [&](int x, int y, bool& rev) { return m.admissible_rule(x, y, &rev); }, used);
      if (!adm.is_universal()) {
        declaration_source ds{declaration_source::kind::admissible_rule, {}, {}};
        for (const auto* r : used) ds.where.push_back(r->where);
        ds.text = fmt::format("the admissible rule '{}' (for slots {} and {})", source_text(src, used[0]->where),
                              a.name, b.name);
        add(std::move(ds), {allen::relation_item{i, j, adm}});
      }
    }
  }
  for (int i = 0; i < p.nodes; ++i) {
    const auto& s = c.slots[i];
    declaration_source ds{declaration_source::kind::duration, {}, {}};
    for (int l : s.labels) {
      const auto& lab = m.labels[l];
      if (lab.composite >= 0) {
        const auto& sub = m.composites[lab.composite];
        ds.where.push_back(sub.within ? sub.within_where : sub.where);
      } else {
        ds.where.push_back(lab.duration.where.empty() ? lab.where : lab.duration.where);
      }
    }
    std::string labels;
    for (int l : s.labels) labels += (labels.empty() ? "" : " | ") + m.labels[l].name;
    ds.text = fmt::format("the duration of slot {} ({})", s.name, labels);
    add(std::move(ds), {allen::duration_item{i, slot_duration(m, s)}});
  }
  if (c.within) {
    add({declaration_source::kind::hull, {c.within_where}, "'" + source_text(src, c.within_where) + "'"},
        {allen::hull_item{{std::max(1, c.within->first), c.within->second}}});
  }
  return p;
}

std::vector<soft_item> soft_items_of(const model& m, int index) {
  const composite_model& c = m.composites[index];
  std::vector<soft_item> out;
  auto consider = [&](int i, int j, const rule_model* r, bool reversed) {
    if (!r || r->hard()) return;
    out.push_back({allen::relation_item{i, j, r->oriented(reversed)}, r});
  };
  for (int i = 0; i < static_cast<int>(c.slots.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(c.slots.size()); ++j) {
      // A soft rule applies to a slot pair when every alternative pair falls under it.
      const auto& a = c.slots[i].labels;
      const auto& b = c.slots[j].labels;
      if (a.size() != 1 || b.size() != 1) continue;
      bool rev = false;
      consider(i, j, m.admissible_rule(a[0], b[0], &rev), rev);
      consider(i, j, composition_rule(m, c.level, a[0], b[0], rev), rev);
    }
  }
  return out;
}

namespace detail {

namespace {

// "X is" or, for several declarations at one place, "the durations of slots a (x), b (y) and c (z) are".
std::string blamed_text(const std::vector<std::string>& texts) {
  if (texts.size() == 1) return texts[0] + " is";
  const std::string prefix = "the duration of slot ";
  bool all_durations = std::all_of(texts.begin(), texts.end(), [&](const std::string& t) { return t.starts_with(prefix); });
  std::vector<std::string> parts;
  for (const auto& t : texts) parts.push_back(all_durations ? t.substr(prefix.size()) : t);
  std::string list;
  for (std::size_t i = 0; i < parts.size(); ++i) list += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return (all_durations ? "the durations of slots " + list : list) + " are";
}

// An abandoned search's verdicts are not answers: nothing more may be concluded from them.
void throw_if_cancelled(const check_options& opts) {
  if (opts.cancel && opts.cancel->load(std::memory_order_relaxed)) throw cancelled();
}

}  // namespace

void check_consistency(context& cx) {
  model& m = cx.m;
  // Level by level: a composite's hull bounds are the slot durations of the level above.
  std::vector<int> order(m.composites.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return m.composites[a].level < m.composites[b].level; });
  for (int ci : order) {
    composite_model& c = m.composites[ci];
    if (c.slots.empty()) continue;
    std::vector<declaration_source> sources;
    allen::composite_problem problem = composite_problem_of(m, ci, cx.src, sources);
    problem.node_limit = cx.opts.budget.search_nodes;
    problem.cancel = cx.opts.cancel;
    allen::composite_result r = allen::check_composite(problem);
    throw_if_cancelled(cx.opts);
    const auto n = static_cast<std::size_t>(problem.nodes);
    if (r.result == allen::verdict::unknown) {
      cx.warning("W0314", c.where,
                 fmt::format("the consistency of composite '{}' could not be decided within the search limit", c.name));
      continue;
    }
    if (!r.consistent()) {
      // The primary location is the first conflicting declaration in the source.
      std::vector<int> conflict = r.conflict;
      std::sort(conflict.begin(), conflict.end(), [&](int a, int b) {
        return sources[a].where.front().begin < sources[b].where.front().begin;
      });
      bool metric = r.kind == allen::conflict_kind::metric;
      std::string message =
          metric ? fmt::format("composite '{}' can never occur: its constraints cannot hold with these durations", c.name)
                 : fmt::format("composite '{}' can never occur: its constraints are inconsistent", c.name);
      // One entry per source location: declarations that share a location (e.g. one label line
      // giving the durations of several slots) are reported together.
      std::vector<std::pair<span, std::vector<std::string>>> places;
      for (int k : conflict) {
        for (const auto& w : sources[k].where) {
          auto it = std::find_if(places.begin(), places.end(), [&](const auto& p) { return p.first == w; });
          if (it == places.end()) places.push_back({w, {sources[k].text}});
          else if (std::find(it->second.begin(), it->second.end(), sources[k].text) == it->second.end())
            it->second.push_back(sources[k].text);
        }
      }
      span primary = places.empty() ? c.where : places.front().first;
      auto& d = cx.error(metric ? "E0313" : "E0301", primary, message);
      for (std::size_t k = 1; k < places.size(); ++k) {
        context::note(d, places[k].first, blamed_text(places[k].second) + " part of the conflict");
      }
      if (!places.empty() && places.front().second.size() > 1) {
        d.notes.insert(d.notes.begin(), {blamed_text(places.front().second) + " part of the conflict (shown above)", primary, true});
      }
      context::hint(d, places.size() > 1 ? "removing or relaxing any one of these declarations makes the rest consistent"
                                         : "relax this declaration");
      if (!r.minimal) context::hint(d, "the search limit was reached: this set may not be minimal");
      continue;
    }
    c.consistent = true;
    c.written.assign(r.written.data(), r.written.data() + n * n);
    if (r.closed) c.closed.assign(r.closed->data(), r.closed->data() + n * n);
    c.witness.clear();
    for (const auto& t : r.times) c.witness.emplace_back(static_cast<long>(t.start), static_cast<long>(t.end));
    auto hull = allen::hull_duration_bounds(problem, cx.opts.budget.hull_leaves);
    throw_if_cancelled(cx.opts);
    c.hull_min = static_cast<long>(hull.min);
    c.hull_max = hull.max >= allen::unbounded ? 0 : static_cast<long>(hull.max);
    m.labels[c.label].duration.min = static_cast<int>(std::max<long>(1, c.hull_min));
    m.labels[c.label].duration.max = c.hull_max > 0 ? static_cast<int>(c.hull_max) : 0;

    auto soft = soft_items_of(m, ci);
    if (!soft.empty()) {
      std::vector<allen::relation_item> items;
      for (const auto& s : soft) items.push_back(s.item);
      auto ok = allen::satisfiable_with(problem, items);
      throw_if_cancelled(cx.opts);
      for (std::size_t k = 0; k < soft.size(); ++k) {
        if (ok[k]) continue;
        auto& d = cx.warning("W0315", soft[k].rule->where,
                             fmt::format("the soft rule '{}' can never hold in composite '{}' (slots {} and {}); it "
                                         "only lowers the plausibility of every instance",
                                         source_text(cx.src, soft[k].rule->where), c.name,
                                         c.slots[soft[k].item.from].name, c.slots[soft[k].item.to].name));
        context::note(d, c.where, fmt::format("composite '{}' is declared here", c.name));
      }
    }
  }
}

}  // namespace detail
}  // namespace maherp::compiler
