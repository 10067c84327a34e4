// Complete consistency of Allen networks: backtracking search with closure at every node.
//
// The search (Nebel 1997; heuristics as in GQR): close the network; pick a pair whose relation is
// outside the split class; branch two ways on it: first one piece of its split (subclasses.hpp),
// the one of highest weight (least restrictive), then the rest of the relation; close
// incrementally after each choice and undo through a trail on failure.
//   Variable order: the pair of the last conflict first (the one whose first branch just failed),
//   otherwise the smallest weight(relation) / conflicts(pair), where the conflict counts of the
//   three pairs of a triangle grow each time closure empties a relation through it (dom/wdeg).
//   Weights measure restrictiveness: a basic relation weighs the total size of its compositions
//   with all basic relations.
//   With look-ahead (on by default from the first failed branch, when the search restarts from
//   the root), the 16 best pairs by that key are probed at every node: both branches closed and
//   undone; a failing branch fixes the other at once, otherwise the search branches on the pair
//   whose branches refine most.
// Optionally the search restarts from the root after a Luby sequence of failure budgets, keeping
// the conflict counts; it stays complete since the budgets grow without bound.
// With the ORD-Horn class a node where every relation is ORD-Horn and closure found no empty
// relation is consistent (Nebel & Bürckert), so the search stops there; a witness scenario is then
// read off by fixing one pair at a time to a basic relation and closing again, which never needs
// to backtrack more than one step (the network stays ORD-Horn, where closure decides).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>

#include "maherp/compiler/allen/closure.hpp"
#include "maherp/compiler/allen/network.hpp"
#include "maherp/compiler/allen/subclasses.hpp"

namespace maherp::compiler::allen {

enum class verdict : std::uint8_t {
  consistent,
  inconsistent,
  unknown,  // the search hit its node limit before deciding
};

struct search_options {
  split_class split = split_class::ord_horn;
  // Read off an atomic witness scenario after deciding consistency.
  bool want_scenario = true;
  // Stop with verdict::unknown after this many search nodes (0: no limit).
  std::uint64_t node_limit = 0;
  // Stop with verdict::unknown once the search has run this long, in seconds (0: no limit).
  double time_limit_seconds = 0;
  // Stop with verdict::unknown at the next search node once this flag reads true (another
  // thread sets it to abandon the search, e.g. a language server when the text has changed).
  const std::atomic<bool>* cancel = nullptr;
  // Optional extra test at every search node, after closure succeeded: return false to prune the
  // node. `leaf` is true when every relation is in the split class. The metric layer uses it.
  std::function<bool(const network& current, bool leaf)> node_check;
  // When true the search never stops at a consistent leaf: every leaf is visited (the node check
  // sees each one; its result only decides whether the leaf counts as consistent). Used to
  // enumerate scenarios, e.g. for duration bounds.
  bool visit_all_leaves = false;
  // Restart the search from the root after restart_base * luby(k) failed branches in run k,
  // keeping the conflict counts (0: never restart). Ignored when visit_all_leaves is set.
  std::uint64_t restart_base = 0;
  // Look-ahead: at every node, close both branches of each of the `lookahead` best candidate
  // pairs and undo them; a branch that fails forces the other, otherwise the candidate whose two
  // branches refine most (the product of their counts) is the one branched on. 0 turns it off.
  // Ignored when visit_all_leaves is set.
  int lookahead = 16;
  // Look-ahead only once the search has undone this many choices, restarting from the root
  // then (0: from the start). The default, 1, leaves networks that the plain search decides
  // without a single failed branch to it (7 times faster on easy networks) and costs the hard
  // ones nothing measurable.
  std::uint64_t lookahead_after = 1;
  // Look-ahead only at nodes fewer than this many choices below the root (0: at every depth).
  std::size_t lookahead_depth = 0;
  // The closure kernel (closure.hpp); unset: the fastest this processor runs. All give the same
  // search; solve throws allen::error for a kernel the processor does not run.
  std::optional<closure_kernel> kernel;
};

struct search_statistics {
  std::uint64_t nodes = 0;       // search nodes (the root counts as one)
  std::uint64_t backtracks = 0;  // choices undone
  std::uint64_t revisions = 0;   // closure queue pops, all closures together
  std::uint64_t changes = 0;     // relations refined by closure, all closures together
  std::uint64_t leaves = 0;      // nodes where every relation was in the split class
  std::uint64_t restarts = 0;    // times the search went back to the root
  std::uint64_t probes = 0;      // look-ahead closures (undone)
  std::uint64_t forced = 0;      // relations the look-ahead fixed without branching
  double closure_seconds = 0;    // the initial closure
  double search_seconds = 0;     // everything after it (search and witness)
};

struct solve_result {
  verdict result = verdict::unknown;
  // The initial closure: when it found an empty relation, `root.consistent` is false and `closed`
  // is the input network unchanged.
  closure_result root;
  network closed;    // the network after the initial closure
  network scenario;  // an atomic witness (size 0 unless consistent and want_scenario)
  search_statistics stats;
};

// Decides the network. `input` is not changed.
solve_result solve(const network& input, const search_options& options = {});

// Closure only (`maherp allen --pc-only`): verdict consistent means no empty relation appeared.
solve_result close_only(const network& input, std::optional<closure_kernel> kernel = {});

// The name of a kernel (`portable`, `avx2`, `avx512`) and back (nullopt for an unknown name).
std::string_view kernel_name(closure_kernel k);
std::optional<closure_kernel> kernel_from_name(std::string_view name);

}  // namespace maherp::compiler::allen
