// The consistency check of a composite: declarations in, verdict, witness and minimal conflict out.
//
// This is the entry point for the compiler's composite-consistency pass. The caller (the front
// end) numbers the composite's slots 0..nodes-1 and turns everything that constrains them into
// DECLARATIONS, each with an opaque integer id of its own choosing (e.g. an index into its table of
// source locations). A declaration contributes one or more items:
//
//   relation_item  slot `from` relates to slot `to` by one of `allowed` (a constraint `x R y`, or
//                  what one composition/admissible rule imposes on one slot pair);
//   duration_item  slot `node` lasts [lo, hi] samples (a label's duration support, `within`);
//   hull_item      the composite's hull (max end - min start) lasts [lo, hi] samples
//                  (`duration within`).
//
// Items of several declarations on the same thing intersect. Background constraints that are not
// the author's (that nobody should be blamed for) go into `composite_problem::node_durations`; they
// are always in force and never reported.
//
// What is decided (see docs/consistency.md): whether some assignment of integer sample times to
// every slot's [start, end) satisfies all items, where `before` needs a gap of at least one sample
// and `meets` a shared endpoint. Qualitatively by closure and then complete search (solver.hpp);
// with durations or a hull bound by searching over convex relations whose endpoint STP (metric.hpp)
// is solvable. Exact: no approximation, unless a search node limit is hit (verdict::unknown).
//
// Order independence: the verdict does not depend on the order of declarations or of items (the
// network is an intersection). The minimal conflict is found by deletion over the declarations in
// a canonical order that depends only on their contents (kinds, slot numbers, relations, bounds;
// ids only break ties between identical declarations), so permuting the declarations or their ids
// (without changing contents) reports the same set of declarations.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "maherp/compiler/allen/metric.hpp"
#include "maherp/compiler/allen/network.hpp"
#include "maherp/compiler/allen/solver.hpp"

namespace maherp::compiler::allen {

struct relation_item {
  int from = 0;
  int to = 0;
  relation allowed = relation::universal();
};

struct duration_item {
  int node = 0;
  sample_range bounds;
};

struct hull_item {
  sample_range bounds;
};

using item = std::variant<relation_item, duration_item, hull_item>;

struct declaration {
  int id = 0;
  std::vector<item> items;
};

struct composite_problem {
  int nodes = 0;
  std::vector<declaration> declarations;
  // Background duration support per slot (e.g. the label durations when the front end does not
  // want them blamed); missing entries mean [1, unbounded].
  std::vector<sample_range> node_durations;
  // Search nodes allowed per consistency decision (0: unlimited). Reaching it gives
  // verdict::unknown instead of an answer; explanations then keep the declarations they could
  // not decide about (the reported set is still inconsistent, but maybe not minimal).
  std::uint64_t node_limit = 200000;
  // Set by another thread to abandon the work: every search then stops at its next node with
  // verdict::unknown (the results are of no use afterwards; the caller discards them).
  const std::atomic<bool>* cancel = nullptr;
};

// Which part of the reasoning found the (minimal) conflict.
enum class conflict_kind : std::uint8_t {
  none,         // consistent, or undecided
  closure,      // path consistency derived an empty relation
  qualitative,  // closure passed, but no atomic scenario exists (like Allen's 1983 example)
  metric,       // scenarios exist, but none has sample times within the duration and hull bounds
};

struct composite_statistics {
  std::uint64_t decisions = 0;     // consistency decisions made (1 + those of the explanation)
  std::uint64_t search_nodes = 0;  // over all decisions
  std::uint64_t revisions = 0;     // closure queue pops over all decisions
  std::uint64_t stp_solves = 0;    // endpoint STPs solved
  double seconds = 0;
};

struct composite_result {
  verdict result = verdict::unknown;
  bool consistent() const { return result == verdict::consistent; }

  // The relations as written: the intersection of all relation items per pair (universal where
  // nothing was said), diagonal `equals`.
  network written;
  // `written` after path consistency; absent when closure found an empty relation.
  std::optional<network> closed;
  // When consistent: an atomic witness scenario and integer sample times for it, start/end per
  // slot (end exclusive, earliest start 0; the earliest schedule of that scenario).
  network scenario;
  std::vector<interval_times> times;

  // When inconsistent: a minimal set of declaration ids whose conjunction (with the background
  // durations) is inconsistent; removing any one of them makes the rest consistent. Sorted
  // ascending. `minimal` is false only when a search limit prevented proving minimality.
  std::vector<int> conflict;
  bool minimal = true;
  conflict_kind kind = conflict_kind::none;

  composite_statistics stats;
};

// Decides the composite and, when inconsistent, explains it. Throws allen::error for a slot index
// outside 0..nodes-1 or nodes outside 0..max_nodes (caller bugs); anything else, including empty
// relations and lo > hi bounds, is a user-level inconsistency reported in the result.
composite_result check_composite(const composite_problem& problem);

// Soft rules: for each requested item, whether some consistent scenario (with sample times
// within all bounds) also satisfies it. All false when the problem itself is inconsistent. A soft
// item that the node limit leaves undecided counts as satisfiable (it was not shown impossible).
std::vector<bool> satisfiable_with(const composite_problem& problem,
                                   std::span<const relation_item> soft);

// One pair whose relation after closure is strictly smaller than what was written.
struct implied_relation {
  int from = 0;  // from < to
  int to = 0;
  relation written;
  relation closed;
};
// The relations that closure implied beyond what was written (for `maherp explain`), in pair
// order. Empty when closure found an empty relation.
std::vector<implied_relation> implied_relations(const composite_problem& problem);

// The exact minimal network: for each pair, the basic relations that occur in at least one
// consistent scenario with sample times within all bounds. Costs up to 13 decisions per pair;
// meant for composites (a few dozen slots). Size 0 when inconsistent.
network feasible_relations(const composite_problem& problem);

// The hull durations a composite can take, for the level above ("bottom-up duration bounds").
struct hull_bounds {
  bool consistent = false;
  std::int64_t min = 0;  // samples
  std::int64_t max = 0;  // samples; `unbounded` when nothing bounds it
  // true: min and max are the smallest and largest hull of a consistent scenario with times
  // (exact extremes; durations in between may in rare cases be unreachable). false: the scenario
  // enumeration hit `leaf_limit`, and [min, max] is a sound outer bound (the closed network's
  // endpoint relaxation).
  bool exact = true;
};
hull_bounds hull_duration_bounds(const composite_problem& problem,
                                 std::uint64_t leaf_limit = 20000);

}  // namespace maherp::compiler::allen
