// Path consistency (algebraic closure) of a network, with a queue of changed edges.
//
// Closure refines every relation R(i,k) to R(i,k) ∩ R(i,j)∘R(j,k) for all triangles until nothing
// changes. It is sound (it removes only basic relations no solution can use) but not complete for
// the full algebra: a closed network without an empty relation may still have no solution (see
// solver.hpp). It is complete for networks whose relations are all ORD-Horn.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "maherp/compiler/allen/network.hpp"

namespace maherp::compiler::allen {

struct closure_result {
  bool consistent = true;
  // When not consistent: the pair whose relation became empty (from < to), and the third node of
  // the triangle whose composition emptied it (-1 when the relation was given empty, or when a
  // diagonal excluded `equals`; then from == to).
  edge empty;
  int via = -1;
  std::uint64_t revisions = 0;  // edges taken from the queue
  std::uint64_t changes = 0;    // relations refined
};

// One undo record: the relation that pair (from < to) held before the closure changed it.
struct trail_entry {
  std::uint32_t index;  // from * n + to
  std::uint16_t old_bits;
};

// How a pair is revised: all three give the same closure, revision for revision and change for
// change; the vector ones compose 16 (AVX2) or 32 (AVX-512 BW) pairs per instruction sequence.
enum class closure_kernel : std::uint8_t { portable, avx2, avx512 };

// The reusable workspace of the closure: the priority queue of changed edges. Allocation happens
// only when a network larger than any before is seen, never inside the propagation loop.
//
// The queue is weighted: edges are revised in order of increasing number of basic relations (13
// buckets, FIFO within a bucket), so the most constrained relations propagate first, as in GQR.
class path_consistency {
 public:
  // Uses the fastest kernel this processor runs.
  path_consistency();
  // Whether this processor runs a kernel (checked once, at run time).
  static bool kernel_available(closure_kernel k);
  // The fastest available: avx512, then avx2, then portable.
  static closure_kernel best_kernel();
  // Selects a kernel; false (and no change) when this processor does not run it.
  bool use_kernel(closure_kernel k);
  closure_kernel kernel() const { return kernel_; }
  // Full closure: every non-universal pair is queued.
  closure_result run(network& net);
  // Incremental closure after the caller refined the given pairs of an already closed network.
  // When `trail` is given, every change is recorded there so the caller can undo it.
  closure_result run(network& net, std::span<const edge> changed,
                     std::vector<trail_entry>* trail = nullptr);

 private:
  void prepare(int n);
  void push(std::uint32_t index, int weight);
  closure_result propagate(network& net, std::vector<trail_entry>* trail);
  void clear();

  int n_ = 0;
  std::vector<std::uint8_t> queued_;  // per pair index: bucket it is queued in, 0 when not queued
  std::vector<std::uint32_t> buckets_[14];
  std::size_t heads_[14] = {};
  int lowest_ = 14;
  // composition rows for the edge under revision (see propagate)
  alignas(64) std::uint16_t a_lo_[128], c_lo_[128], a_hi_[64], c_hi_[64];
  // the revised rows i and j of the edge under revision, before they are applied
  std::vector<std::uint16_t> new_i_, new_j_;
  std::vector<std::uint32_t> changed_i_, changed_j_;  // per 32 entries: which changed
  closure_kernel kernel_ = closure_kernel::portable;
};

// Convenience: a full closure with a temporary workspace.
closure_result close(network& net);

// Undoes trail entries back to `mark` (a size the trail had before).
void undo(network& net, std::vector<trail_entry>& trail, std::size_t mark);

}  // namespace maherp::compiler::allen
