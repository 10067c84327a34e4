// Composite consistency: building the network from declarations, deciding it, explaining failure.
#include "maherp/compiler/allen/composite.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <tuple>

namespace maherp::compiler::allen {
namespace {

using clock_type = std::chrono::steady_clock;

// The network and metric bounds of a set of declarations.
struct built {
  network net;
  metric_constraints metric;
};

sample_range intersect(sample_range a, sample_range b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

void check_node(int node, int nodes) {
  if (node < 0 || node >= nodes)
    throw error("allen::check_composite: slot " + std::to_string(node) + " outside 0.." +
                std::to_string(nodes - 1));
}

void validate(const composite_problem& p) {
  if (p.nodes < 0 || p.nodes > max_nodes)
    throw error("allen::check_composite: " + std::to_string(p.nodes) + " slots");
  for (const auto& d : p.declarations)
    for (const auto& it : d.items) {
      if (const auto* r = std::get_if<relation_item>(&it)) {
        check_node(r->from, p.nodes);
        check_node(r->to, p.nodes);
      } else if (const auto* u = std::get_if<duration_item>(&it)) {
        check_node(u->node, p.nodes);
      }
    }
}

void apply(built& b, const declaration& d) {
  for (const auto& it : d.items) {
    if (const auto* r = std::get_if<relation_item>(&it)) {
      b.net.constrain(r->from, r->to, r->allowed);
    } else if (const auto* u = std::get_if<duration_item>(&it)) {
      auto& slot = b.metric.durations[static_cast<std::size_t>(u->node)];
      slot = intersect(slot, u->bounds);
    } else if (const auto* h = std::get_if<hull_item>(&it)) {
      b.metric.hull = b.metric.hull ? intersect(*b.metric.hull, h->bounds) : h->bounds;
    }
  }
}

// The problem restricted to the declarations at `selected` (indices into problem.declarations).
built build(const composite_problem& p, std::span<const std::size_t> selected,
            std::span<const relation_item> extra = {}) {
  built b{network(p.nodes), {}};
  b.metric.durations.assign(static_cast<std::size_t>(p.nodes), sample_range{});
  for (std::size_t i = 0; i < p.node_durations.size() && i < b.metric.durations.size(); ++i)
    b.metric.durations[i] = intersect(b.metric.durations[i], p.node_durations[i]);
  for (auto k : selected) apply(b, p.declarations[k]);
  for (const auto& r : extra) b.net.constrain(r.from, r.to, r.allowed);
  return b;
}

std::vector<std::size_t> all_indices(const composite_problem& p) {
  std::vector<std::size_t> out(p.declarations.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = k;
  return out;
}

struct decision {
  verdict result = verdict::unknown;
  conflict_kind kind = conflict_kind::none;
  std::optional<network> closed;
  network scenario;
  std::vector<interval_times> times;
};

network scenario_of(const std::vector<interval_times>& times) {
  network net(static_cast<int>(times.size()));
  for (std::size_t i = 0; i < times.size(); ++i)
    for (std::size_t j = i + 1; j < times.size(); ++j)
      net.set(static_cast<int>(i), static_cast<int>(j),
              relation_between(times[i].start, times[i].end, times[j].start, times[j].end));
  return net;
}

// One consistency decision under the problem's search limits (node limit, cancellation).
decision decide(const built& b, const composite_problem& limits, composite_statistics& stats) {
  decision out;
  ++stats.decisions;
  network closed = b.net;
  const auto root = close(closed);
  stats.revisions += root.revisions;
  if (!root.consistent) {
    out.result = verdict::inconsistent;
    out.kind = conflict_kind::closure;
    return out;
  }
  out.closed = closed;
  const bool trivial = is_trivial(b.metric);
  search_options q;
  q.split = split_class::ord_horn;
  q.want_scenario = trivial;
  q.node_limit = limits.node_limit;
  q.cancel = limits.cancel;
  const auto qualitative = solve(closed, q);
  stats.search_nodes += qualitative.stats.nodes;
  stats.revisions += qualitative.stats.revisions;
  if (qualitative.result != verdict::consistent) {
    out.result = qualitative.result;
    out.kind = qualitative.result == verdict::inconsistent ? conflict_kind::qualitative
                                                           : conflict_kind::none;
    return out;
  }
  if (trivial) {
    out.scenario = qualitative.scenario;
    ++stats.stp_solves;
    out.times = solve_metric(out.scenario, b.metric, false).times;
    out.result = verdict::consistent;
    return out;
  }
  // Durations or a hull bound: search convex relations whose endpoint STP has a solution. The
  // STP of a node with non-convex relations is a relaxation (prunes soundly); at a leaf (all
  // relations convex) it is exact, and its earliest schedule is the witness.
  search_options m;
  m.split = split_class::convex;
  m.want_scenario = false;
  m.node_limit = limits.node_limit;
  m.cancel = limits.cancel;
  m.node_check = [&](const network& current, bool leaf) {
    ++stats.stp_solves;
    auto r = solve_metric(current, b.metric, false);
    if (!r.consistent) return false;
    if (leaf) out.times = std::move(r.times);
    return true;
  };
  const auto metric = solve(closed, m);
  stats.search_nodes += metric.stats.nodes;
  stats.revisions += metric.stats.revisions;
  out.result = metric.result;
  if (metric.result == verdict::consistent) {
    out.scenario = scenario_of(out.times);
  } else {
    out.times.clear();
    if (metric.result == verdict::inconsistent) out.kind = conflict_kind::metric;
  }
  return out;
}

// Canonical content key of a declaration: its items as sorted tuples, relations oriented from the
// smaller slot number to the larger.
using item_key = std::tuple<int, int, int, std::int64_t, std::int64_t>;
std::vector<item_key> key_of(const declaration& d) {
  std::vector<item_key> out;
  for (const auto& it : d.items) {
    if (const auto* r = std::get_if<relation_item>(&it)) {
      const bool swap = r->from > r->to;
      const relation rel = swap ? converse(r->allowed) : r->allowed;
      out.emplace_back(0, std::min(r->from, r->to), std::max(r->from, r->to), rel.bits(), 0);
    } else if (const auto* u = std::get_if<duration_item>(&it)) {
      out.emplace_back(1, u->node, 0, u->bounds.lo, u->bounds.hi);
    } else if (const auto* h = std::get_if<hull_item>(&it)) {
      out.emplace_back(2, 0, 0, h->bounds.lo, h->bounds.hi);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::size_t> canonical_order(const composite_problem& p) {
  std::vector<std::size_t> order = all_indices(p);
  std::vector<std::vector<item_key>> keys;
  keys.reserve(order.size());
  for (const auto& d : p.declarations) keys.push_back(key_of(d));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (keys[a] != keys[b]) return keys[a] < keys[b];
    return p.declarations[a].id < p.declarations[b].id;
  });
  return order;
}

bool has_relation_item(const declaration& d) {
  return std::any_of(d.items.begin(), d.items.end(),
                     [](const item& it) { return std::holds_alternative<relation_item>(it); });
}

}  // namespace

composite_result check_composite(const composite_problem& problem) {
  validate(problem);
  const auto t0 = clock_type::now();
  composite_result out;
  const auto everything = all_indices(problem);
  {
    built written = build(problem, everything);
    out.written = written.net;
    auto d = decide(written, problem, out.stats);
    out.result = d.result;
    out.closed = std::move(d.closed);
    out.kind = d.kind;
    if (d.result == verdict::consistent) {
      out.scenario = std::move(d.scenario);
      out.times = std::move(d.times);
    }
  }
  if (out.result == verdict::inconsistent) {
    // Deletion over the candidates in canonical order. A conflict found by closure or by the
    // qualitative search involves relation items only, so only declarations with some relation
    // item are candidates then (the rest are dropped without a test).
    std::vector<std::size_t> set;
    for (auto k : canonical_order(problem))
      if (out.kind == conflict_kind::metric || has_relation_item(problem.declarations[k]))
        set.push_back(k);
    for (std::size_t pos = 0; pos < set.size();) {
      std::vector<std::size_t> without = set;
      without.erase(without.begin() + static_cast<std::ptrdiff_t>(pos));
      const auto d = decide(build(problem, without), problem, out.stats);
      if (d.result == verdict::inconsistent) {
        set = std::move(without);
      } else {
        if (d.result == verdict::unknown) out.minimal = false;
        ++pos;
      }
    }
    out.kind = decide(build(problem, set), problem, out.stats).kind;
    for (auto k : set) out.conflict.push_back(problem.declarations[k].id);
    std::sort(out.conflict.begin(), out.conflict.end());
  }
  out.stats.seconds = std::chrono::duration<double>(clock_type::now() - t0).count();
  return out;
}

std::vector<bool> satisfiable_with(const composite_problem& problem,
                                   std::span<const relation_item> soft) {
  validate(problem);
  for (const auto& r : soft) {
    check_node(r.from, problem.nodes);
    check_node(r.to, problem.nodes);
  }
  std::vector<bool> out(soft.size(), false);
  composite_statistics stats;
  const auto everything = all_indices(problem);
  const auto base = decide(build(problem, everything), problem, stats);
  if (base.result != verdict::consistent) return out;
  for (std::size_t k = 0; k < soft.size(); ++k) {
    // The witness already satisfies it: no search needed.
    const relation found = base.scenario.at(soft[k].from, soft[k].to);
    if (soft[k].allowed.includes(found)) {
      out[k] = true;
      continue;
    }
    out[k] = decide(build(problem, everything, std::span<const relation_item>(&soft[k], 1)),
                    problem, stats)
                 .result != verdict::inconsistent;  // undecided within the limit: not shown impossible
  }
  return out;
}

std::vector<implied_relation> implied_relations(const composite_problem& problem) {
  validate(problem);
  const auto b = build(problem, all_indices(problem));
  network closed = b.net;
  std::vector<implied_relation> out;
  if (!close(closed).consistent) return out;
  for (int i = 0; i < problem.nodes; ++i)
    for (int j = i + 1; j < problem.nodes; ++j)
      if (closed.at(i, j) != b.net.at(i, j)) out.push_back({i, j, b.net.at(i, j), closed.at(i, j)});
  return out;
}

network feasible_relations(const composite_problem& problem) {
  validate(problem);
  composite_statistics stats;
  const auto everything = all_indices(problem);
  const auto b = build(problem, everything);
  const auto base = decide(b, problem, stats);
  if (base.result != verdict::consistent) return network(0);
  const int n = problem.nodes;
  network feasible(n);
  std::vector<std::uint16_t> seen(static_cast<std::size_t>(n * n), 0);
  auto mark = [&](const network& scenario) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        seen[static_cast<std::size_t>(i * n + j)] |= scenario.at(i, j).bits();
  };
  mark(base.scenario);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      for (basic x : base.closed->at(i, j)) {
        if ((seen[static_cast<std::size_t>(i * n + j)] >> static_cast<int>(x)) & 1u) continue;
        const relation_item probe{i, j, relation(x)};
        const auto d = decide(build(problem, everything, std::span<const relation_item>(&probe, 1)),
                              problem, stats);
        if (d.result == verdict::consistent) mark(d.scenario);
      }
      feasible.set(i, j, relation{seen[static_cast<std::size_t>(i * n + j)]});
    }
  return feasible;
}

hull_bounds hull_duration_bounds(const composite_problem& problem, std::uint64_t leaf_limit) {
  validate(problem);
  hull_bounds out;
  const auto b = build(problem, all_indices(problem));
  network closed = b.net;
  if (!close(closed).consistent) return out;
  if (problem.nodes == 0) {
    out.consistent = true;
    return out;
  }
  std::int64_t best_min = unbounded, best_max = -1;
  std::uint64_t leaves = 0;
  bool gave_up = false;
  search_options m;
  m.split = split_class::convex;
  m.want_scenario = false;
  m.visit_all_leaves = true;
  m.node_limit = problem.node_limit;
  m.cancel = problem.cancel;
  m.node_check = [&](const network& current, bool leaf) {
    if (gave_up) return false;
    const auto r = solve_metric(current, b.metric, false);
    if (!r.consistent) return false;
    if (!leaf)
      return !(r.min_hull >= best_min && r.max_hull <= best_max);  // cannot widen the range
    if (++leaves > leaf_limit) {
      gave_up = true;
      return false;
    }
    best_min = std::min(best_min, r.min_hull);
    best_max = std::max(best_max, r.max_hull);
    return true;
  };
  const auto result = solve(closed, m);
  if (gave_up || result.result == verdict::unknown) {
    const auto relaxed = solve_metric(closed, b.metric, false);
    out.consistent = relaxed.consistent;
    out.min = relaxed.min_hull;
    out.max = relaxed.max_hull;
    out.exact = false;
    return out;
  }
  if (best_max < 0) return out;  // no leaf had times
  out.consistent = true;
  out.min = best_min;
  out.max = best_max;
  return out;
}

}  // namespace maherp::compiler::allen
