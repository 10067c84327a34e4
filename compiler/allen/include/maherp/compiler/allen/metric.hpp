// The metric layer: interval endpoints as integer sample times, a simple temporal problem (STP).
//
// Node i is the interval [s_i, e_i] in samples (half-open in the runtime: it covers s_i..e_i-1),
// so its duration is e_i - s_i >= 1. The variables are s_i = 2i, e_i = 2i+1 and two hull nodes
// H_s = 2n, H_e = 2n+1 with H_s <= s_i and e_i <= H_e for every i.
//
// A relation translates, for each of the four endpoint pairs of i and j, into the tightest point
// constraint that all its basic relations share: always < gives y - x >= 1 (a gap of at least one
// sample, e.g. `before`: e_i + 1 <= s_j), always = gives x = y (`meets`: e_i = s_j), <= gives
// y - x >= 0; pairs whose order is not fixed (or only fixed up to !=) give nothing. For a convex
// relation (subclasses.hpp), in particular a basic one, this translation is exact.
//
// Durations add lo_i <= e_i - s_i <= hi_i. The hull (max end - min start) bound [lo, hi]: the
// upper bound is exact as H_e - H_s <= hi (the hull nodes may sit on the extreme endpoints); the
// lower bound is a disjunction (some pair must span lo), decided exactly from all-pairs shortest
// paths: the STP admits hull >= lo iff max over i, j of the tightest upper bound on e_j - s_i is at
// least lo (an STP's bound on a difference is attained), and a witness then adds e_j - s_i >= lo
// for the first such maximising pair.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "maherp/compiler/allen/network.hpp"

namespace maherp::compiler::allen {

// "No upper bound". Large enough for any sample count, small enough that sums never overflow.
inline constexpr std::int64_t unbounded = std::numeric_limits<std::int64_t>::max() / 8;

// A closed range of samples [lo, hi]; hi may be `unbounded`.
struct sample_range {
  std::int64_t lo = 1;
  std::int64_t hi = unbounded;
  friend bool operator==(const sample_range&, const sample_range&) = default;
};

struct metric_constraints {
  // Duration support per node; missing entries (or an empty vector) mean [1, unbounded]. A lower
  // bound below 1 counts as 1 (an interval covers at least one sample).
  std::vector<sample_range> durations;
  // Bound on the hull (max end - min start) of all nodes, if any.
  std::optional<sample_range> hull;
};

// Where a difference constraint comes from, for reporting a negative cycle.
struct constraint_origin {
  enum class kind : std::uint8_t {
    relation,        // the relation between nodes a and b
    duration_lower,  // e_a - s_a >= lo
    duration_upper,  // e_a - s_a <= hi
    hull_start,      // H_s <= s_a
    hull_end,        // e_a <= H_e
    hull_upper,      // H_e - H_s <= hi
    hull_lower,      // e_b - s_a >= lo (added for the witness only)
  };
  kind what = kind::relation;
  int a = -1;
  int b = -1;
};

// x[to] - x[from] <= bound.
struct difference_constraint {
  int from = 0;
  int to = 0;
  std::int64_t bound = 0;
  constraint_origin origin;
};

// Variable names for messages: "s3", "e3", "hull_start", "hull_end".
std::string variable_name(int variable, int nodes);
// "e0 - s1 <= -1 (relation of 0 to 1)".
std::string describe(const difference_constraint& c, int nodes);

struct interval_times {
  std::int64_t start = 0;
  std::int64_t end = 0;
  friend bool operator==(const interval_times&, const interval_times&) = default;
};

struct metric_result {
  bool consistent = false;
  // The earliest schedule (every endpoint at its smallest value), shifted so the earliest start
  // is 0. Only when consistent.
  std::vector<interval_times> times;
  // When inconsistent because of a negative cycle: its constraints in order (each one's `to` is
  // the next one's `from`); their bounds sum to a negative number.
  std::vector<difference_constraint> negative_cycle;
  // When inconsistent because the hull cannot reach its lower bound: the longest hull possible.
  bool hull_too_short = false;
  std::int64_t longest_hull = 0;
  // Smallest and largest hull over all solutions (only when consistent; max may be `unbounded`).
  std::int64_t min_hull = 0;
  std::int64_t max_hull = 0;
};

// The difference constraints of a network (relations translated as above) and its metric bounds.
// The hull lower bound is not among them (it is no difference constraint).
std::vector<difference_constraint> endpoint_constraints(const network& net,
                                                        const metric_constraints& metric);

// Decides the STP of `net` (exact when every relation is convex, e.g. an atomic scenario; a sound
// relaxation otherwise) with the metric bounds. With `want_cycle` false an inconsistent STP leaves
// `negative_cycle` empty: a search that only prunes on the verdict skips the Bellman-Ford pass that
// extracts the cycle.
metric_result solve_metric(const network& net, const metric_constraints& metric, bool want_cycle = true);

// True when the bounds are those every network satisfies anyway (all durations [1, unbounded], no
// hull bound): then every qualitatively consistent scenario has integer times.
bool is_trivial(const metric_constraints& metric);

}  // namespace maherp::compiler::allen
