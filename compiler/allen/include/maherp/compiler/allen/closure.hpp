// Path consistency (algebraic closure) of a network, with a queue of changed edges.
//
// Closure refines every relation R(i,k) to R(i,k) ∩ R(i,j)∘R(j,k) for all triangles until nothing
// changes. It is sound (it removes only basic relations no solution can use) but not complete for
// the full algebra: a closed network without an empty relation may still have no solution (see
// solver.hpp). It is complete for networks whose relations are all ORD-Horn.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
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

// The closure's queue of changed pairs, weighted by the number of basic relations of a pair's
// relation (buckets 1..13, lightest first, FIFO within a bucket), so the most constrained
// relations propagate first, as in GQR. A pair is queued at most once: pushing a queued pair again
// keeps it where it is, or moves it to a lighter bucket when its relation shrank (the old entry
// goes stale and is skipped when reached; should the pair come back to its old bucket after its
// revision, that entry is live again and holds its old place). Memory grows only in reserve() and when a bucket first
// holds more entries than ever before.
class edge_queue {
 public:
  static constexpr int bucket_count = 14;  // bucket 0 is unused: 0 marks "not queued"
  // Bucket of a relation: its number of basic relations. A table built at compile time, since
  // std::popcount is a library call on targets without a popcount instruction enabled.
  static constexpr std::array<std::uint8_t, 8192> weights = [] {
    std::array<std::uint8_t, 8192> t{};
    for (unsigned r = 0; r < 8192; ++r) t[r] = static_cast<std::uint8_t>(std::popcount(r));
    return t;
  }();
  static int weight(std::uint16_t bits) { return weights[bits & 0x1FFFu]; }

  // Makes room for pair indices below `pairs`; every pair starts unqueued.
  void reserve(std::size_t pairs) {
    if (queued_.size() < pairs) queued_.assign(pairs, 0);
  }
  // Queues pair `index` whose relation is `bits` (non-empty).
  [[gnu::always_inline]] void push(std::uint32_t index, std::uint16_t bits) {
    const int w = weights[bits & 0x1FFFu];
    if (queued_[index] != 0 && queued_[index] <= w) return;
    queued_[index] = static_cast<std::uint8_t>(w);
    buckets_[w].push_back(index);
    if (w < lowest_) lowest_ = w;
  }
  // Takes the first pair of the lightest non-empty bucket; false when the queue is empty.
  [[gnu::always_inline]] bool pop(std::uint32_t& index) {
    for (;;) {
      int b = lowest_;
      while (b < bucket_count && heads_[b] == buckets_[b].size()) ++b;
      if (b == bucket_count) return false;
      lowest_ = b;
      const std::uint32_t idx = buckets_[b][heads_[b]++];
      if (heads_[b] == buckets_[b].size()) {
        buckets_[b].clear();
        heads_[b] = 0;
      }
      if (queued_[idx] != b) continue;  // stale: the pair moved to a lighter bucket
      queued_[idx] = 0;
      index = idx;
      return true;
    }
  }
  // Whether pair `index` is queued, and in which bucket (0: not queued).
  int bucket_of(std::uint32_t index) const { return queued_[index]; }
  // Entries held, stale ones included.
  std::size_t entries() const {
    std::size_t total = 0;
    for (int b = 0; b < bucket_count; ++b) total += buckets_[b].size() - heads_[b];
    return total;
  }
  // Empties the queue (after a closure that found an empty relation).
  void clear() {
    for (int b = 0; b < bucket_count; ++b) {
      for (std::size_t h = heads_[b]; h < buckets_[b].size(); ++h) queued_[buckets_[b][h]] = 0;
      buckets_[b].clear();
      heads_[b] = 0;
    }
    lowest_ = bucket_count;
  }

 private:
  std::vector<std::uint8_t> queued_;  // per pair index: bucket it is queued in, 0 when not queued
  std::vector<std::uint32_t> buckets_[bucket_count];
  std::size_t heads_[bucket_count] = {};
  int lowest_ = bucket_count;
};

// How a pair is revised: all three give the same closure, revision for revision and change for
// change; the vector ones compose 16 (AVX2) or 32 (AVX-512 BW) pairs per instruction sequence.
enum class closure_kernel : std::uint8_t { portable, avx2, avx512 };

// The reusable workspace of the closure: the weighted queue of changed edges (edge_queue) and
// scratch rows. Allocation happens only when a network larger than any before is seen.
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
  closure_result propagate(network& net, std::vector<trail_entry>* trail);

  int n_ = 0;
  edge_queue queue_;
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
