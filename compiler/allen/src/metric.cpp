// The endpoint STP of a network: translation, Floyd-Warshall, negative cycles, earliest schedule.
#include "maherp/compiler/allen/metric.hpp"

#include <algorithm>
#include <array>

#include "no_coverage.hpp"

namespace maherp::compiler::allen {
namespace {

// Point-relation codes: which of <, =, > the basic relations of a set allow between two endpoints.
constexpr std::uint8_t lt = 1, eq = 2, gt = 4;

// For each relation: the allowed point relations of (s_i,s_j), (s_i,e_j), (e_i,s_j), (e_i,e_j),
// 3 bits each, read off one endpoint ordering per basic relation.
const std::array<std::uint16_t, 8192>& point_codes() {
  static const auto table = [] {
    std::array<std::uint16_t, basic_count> per_basic{};
    for (int s1 = 0; s1 < 4; ++s1)
      for (int e1 = s1 + 1; e1 < 4; ++e1)
        for (int s2 = 0; s2 < 4; ++s2)
          for (int e2 = s2 + 1; e2 < 4; ++e2) {
            auto code = [](int x, int y) { return x < y ? lt : x == y ? eq : gt; };
            per_basic[static_cast<int>(relation_between(s1, e1, s2, e2))] =
                static_cast<std::uint16_t>(code(s1, s2) | code(s1, e2) << 3 | code(e1, s2) << 6 |
                                           code(e1, e2) << 9);
          }
    std::array<std::uint16_t, 8192> t{};
    for (unsigned r = 0; r < 8192; ++r)
      for (int b = 0; b < basic_count; ++b)
        if ((r >> b) & 1u) t[r] |= per_basic[b];
    return t;
  }();
  return table;
}

using origin_kind = constraint_origin::kind;

}  // namespace

std::string variable_name(int variable, int nodes) {
  if (variable == 2 * nodes) return "hull_start";
  if (variable == 2 * nodes + 1) return "hull_end";
  return (variable % 2 == 0 ? "s" : "e") + std::to_string(variable / 2);
}

std::string describe(const difference_constraint& c, int nodes) {
  std::string out = variable_name(c.to, nodes) + " - " + variable_name(c.from, nodes) +
                    " <= " + std::to_string(c.bound);
  const auto& o = c.origin;
  switch (o.what) {
    case origin_kind::relation:
      out += " (relation of " + std::to_string(o.a) + " to " + std::to_string(o.b) + ")";
      break;
    case origin_kind::duration_lower:
      out += " (minimum duration of " + std::to_string(o.a) + ")";
      break;
    case origin_kind::duration_upper:
      out += " (maximum duration of " + std::to_string(o.a) + ")";
      break;
    case origin_kind::hull_start:
      out += " (hull starts no later than " + std::to_string(o.a) + ")";
      break;
    case origin_kind::hull_end:
      out += " (hull ends no earlier than " + std::to_string(o.a) + ")";
      break;
    case origin_kind::hull_upper:
      out += " (maximum hull duration)";
      break;
    case origin_kind::hull_lower:
      out += " (minimum hull duration)";
      break;
  }
  return out;
}

bool is_trivial(const metric_constraints& metric) {
  for (const auto& d : metric.durations)
    if (d.lo > 1 || d.hi < unbounded) return false;
  return !metric.hull || (metric.hull->lo <= 1 && metric.hull->hi >= unbounded);
}

std::vector<difference_constraint> endpoint_constraints(const network& net,
                                                        const metric_constraints& metric) {
  const int n = net.size();
  const int hs = 2 * n, he = 2 * n + 1;
  std::vector<difference_constraint> out;
  // At most 8 per pair (two per endpoint pair when they are equal), 5 per interval and the hull's:
  // one allocation per call.
  out.reserve(static_cast<std::size_t>(4 * n * (n - 1) + 5 * n + 1));
  const auto& codes = point_codes();
  for (int i = 0; i < n; ++i) {
    if (net.at(i, i).is_empty()) out.push_back({2 * i, 2 * i, -1, {origin_kind::relation, i, i}});
    for (int j = i + 1; j < n; ++j) {
      const relation r = net.at(i, j);
      const constraint_origin o{origin_kind::relation, i, j};
      if (r.is_empty()) {
        out.push_back({2 * i, 2 * i, -1, o});
        continue;
      }
      const std::uint16_t code = codes[r.bits()];
      for (int pair = 0; pair < 4; ++pair) {
        const int p = 2 * i + (pair >> 1), q = 2 * j + (pair & 1);  // p of i, q of j
        const auto c = static_cast<std::uint8_t>((code >> (3 * pair)) & 7u);
        if (c == lt) out.push_back({q, p, -1, o});                   // p - q <= -1
        if (c == (lt | eq) || c == eq) out.push_back({q, p, 0, o});  // p - q <= 0
        if (c == gt) out.push_back({p, q, -1, o});                   // q - p <= -1
        if (c == (gt | eq) || c == eq) out.push_back({p, q, 0, o});  // q - p <= 0
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const sample_range d = i < static_cast<int>(metric.durations.size())
                               ? metric.durations[static_cast<std::size_t>(i)]
                               : sample_range{};
    out.push_back(
        {2 * i + 1, 2 * i, -std::max<std::int64_t>(d.lo, 1), {origin_kind::duration_lower, i, -1}});
    if (d.hi < unbounded)
      out.push_back({2 * i, 2 * i + 1, d.hi, {origin_kind::duration_upper, i, -1}});
    out.push_back({2 * i, hs, 0, {origin_kind::hull_start, i, -1}});
    out.push_back({he, 2 * i + 1, 0, {origin_kind::hull_end, i, -1}});
  }
  if (metric.hull && metric.hull->hi < unbounded)
    out.push_back({hs, he, metric.hull->hi, {origin_kind::hull_upper, -1, -1}});
  return out;
}

namespace {

// A negative cycle by Bellman-Ford from a virtual source joined to every variable.
std::vector<difference_constraint> find_negative_cycle(
    int variables, const std::vector<difference_constraint>& cs) {
  std::vector<std::int64_t> dist(static_cast<std::size_t>(variables), 0);
  std::vector<int> pred(static_cast<std::size_t>(variables), -1);
  int relaxed = -1;
  for (int round = 0; round <= variables; ++round) {
    relaxed = -1;
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const auto& c = cs[k];
      if (dist[static_cast<std::size_t>(c.from)] + c.bound < dist[static_cast<std::size_t>(c.to)]) {
        dist[static_cast<std::size_t>(c.to)] = dist[static_cast<std::size_t>(c.from)] + c.bound;
        pred[static_cast<std::size_t>(c.to)] = static_cast<int>(k);
        relaxed = c.to;
      }
    }
    if (relaxed < 0) return {};
  }
  // Walk back far enough to be on the cycle, then collect it.
  int v = relaxed;
  for (int k = 0; k < variables; ++k)
    v = cs[static_cast<std::size_t>(pred[static_cast<std::size_t>(v)])].from;
  std::vector<difference_constraint> cycle;
  int u = v;
  do {
    const auto& c = cs[static_cast<std::size_t>(pred[static_cast<std::size_t>(u)])];
    cycle.push_back(c);
    u = c.from;
  } while (u != v && cycle.size() <= static_cast<std::size_t>(variables));
  std::reverse(cycle.begin(), cycle.end());
  return cycle;
}

// Floyd-Warshall on the V x V bound matrix d, in place; false when a negative cycle appears (the
// matrix is then partly updated). Fuzzing builds leave this loop out of the coverage
// instrumentation: its branches are the same at every call, and under libFuzzer every comparison
// in it was a hook call, a fifth of the parse-and-check target's time.
MAHERP_NO_COVERAGE bool shortest_paths(std::int64_t* d, std::size_t V) {
  for (std::size_t k = 0; k < V; ++k) {
    const std::int64_t* row_k = d + k * V;
    for (std::size_t a = 0; a < V; ++a) {
      const std::int64_t dak = d[a * V + k];
      if (dak >= unbounded) continue;
      std::int64_t* row_a = d + a * V;
      for (std::size_t b = 0; b < V; ++b) {
        if (row_k[b] >= unbounded) continue;
        const std::int64_t via = dak + row_k[b];
        if (via < row_a[b]) row_a[b] = via;
      }
    }
    for (std::size_t a = 0; a < V; ++a)
      if (d[a * V + a] < 0) return false;
  }
  return true;
}

}  // namespace

metric_result solve_metric(const network& net, const metric_constraints& metric, bool want_cycle) {
  const int n = net.size();
  const int v = 2 * n + 2;
  const int hs = 2 * n, he = 2 * n + 1;
  const auto cs = endpoint_constraints(net, metric);
  metric_result out;

  // d[a*v+b]: tightest upper bound on x_b - x_a.
  const auto V = static_cast<std::size_t>(v);
  std::vector<std::int64_t> d(V * V, unbounded);
  for (std::size_t a = 0; a < V; ++a) d[a * V + a] = 0;
  for (const auto& c : cs) {
    auto& cell = d[static_cast<std::size_t>(c.from) * V + static_cast<std::size_t>(c.to)];
    cell = std::min(cell, c.bound);
  }
  if (!shortest_paths(d.data(), V)) {
    if (want_cycle) out.negative_cycle = find_negative_cycle(v, cs);
    return out;
  }

  auto at = [&](int a, int b) {
    return d[static_cast<std::size_t>(a) * V + static_cast<std::size_t>(b)];
  };
  out.min_hull = -at(he, hs);
  std::int64_t longest = 0;
  int long_s = -1, long_e = -1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (at(2 * i, 2 * j + 1) > longest || long_s < 0) {
        longest = at(2 * i, 2 * j + 1);
        long_s = i;
        long_e = j;
      }
  out.max_hull = n == 0 ? 0 : longest;
  out.longest_hull = out.max_hull;
  if (metric.hull && metric.hull->lo > out.min_hull && n > 0) {
    if (longest < metric.hull->lo) {
      out.hull_too_short = true;
      return out;
    }
    out.min_hull = metric.hull->lo;
    // Add e_j - s_i >= lo for the maximising pair and update all pairs through that edge.
    const int from = 2 * long_e + 1, to = 2 * long_s;
    const std::int64_t w = -metric.hull->lo;
    std::vector<std::int64_t> col(V), row(V);
    for (std::size_t a = 0; a < V; ++a) col[a] = d[a * V + static_cast<std::size_t>(from)];
    for (std::size_t b = 0; b < V; ++b) row[b] = d[static_cast<std::size_t>(to) * V + b];
    for (std::size_t a = 0; a < V; ++a) {
      if (col[a] >= unbounded) continue;
      for (std::size_t b = 0; b < V; ++b) {
        if (row[b] >= unbounded) continue;
        d[a * V + b] = std::min(d[a * V + b], col[a] + w + row[b]);
      }
    }
  }
  // Earliest schedule: x_a = -d(a, H_s), every variable at its lowest value relative to H_s.
  out.times.resize(static_cast<std::size_t>(n));
  std::int64_t first = unbounded;
  for (int i = 0; i < n; ++i) {
    out.times[static_cast<std::size_t>(i)] = {-at(2 * i, hs), -at(2 * i + 1, hs)};
    first = std::min(first, out.times[static_cast<std::size_t>(i)].start);
  }
  for (auto& t : out.times) {
    t.start -= first;
    t.end -= first;
  }
  out.consistent = true;
  return out;
}

}  // namespace maherp::compiler::allen
