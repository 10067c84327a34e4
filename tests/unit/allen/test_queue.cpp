// Tests of the closure's weighted queue: the weight table and "lightest first, each pair once".
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "maherp/compiler/allen/closure.hpp"
#include "maherp/compiler/allen/generator.hpp"

namespace maherp::compiler::allen {
namespace {

// Number of basic relations in a 13-bit set, by testing each bit.
int count_basic(unsigned bits) {
  int count = 0;
  for (int b = 0; b < 13; ++b) count += static_cast<int>((bits >> b) & 1u);
  return count;
}

TEST(EdgeQueue, WeightIsTheNumberOfBasicRelations) {
  for (unsigned r = 0; r < 8192; ++r) {
    EXPECT_EQ(edge_queue::weights[r], count_basic(r)) << "relation " << r;
    EXPECT_EQ(edge_queue::weight(static_cast<std::uint16_t>(r)), count_basic(r));
  }
  EXPECT_EQ(edge_queue::weight(0x1FFF), 13);
  for (int b = 0; b < 13; ++b) EXPECT_EQ(edge_queue::weight(static_cast<std::uint16_t>(1u << b)), 1);
}

TEST(EdgeQueue, APairQueuedTwiceIsTakenOnce) {
  edge_queue q;
  q.reserve(16);
  q.push(3, 0x0003);  // 2 basic relations
  q.push(3, 0x0003);
  q.push(3, 0x0007);  // heavier: stays in its bucket
  EXPECT_EQ(q.bucket_of(3), 2);
  EXPECT_EQ(q.entries(), 1u);
  std::uint32_t idx = 99;
  ASSERT_TRUE(q.pop(idx));
  EXPECT_EQ(idx, 3u);
  EXPECT_EQ(q.bucket_of(3), 0);
  EXPECT_FALSE(q.pop(idx));
}

TEST(EdgeQueue, ARefinedPairMovesToTheLighterBucketOnce) {
  edge_queue q;
  q.reserve(16);
  q.push(1, 0x00FF);  // 8
  q.push(2, 0x001F);  // 5
  q.push(1, 0x0001);  // 1: moves ahead of pair 2; its entry in bucket 8 goes stale
  EXPECT_EQ(q.bucket_of(1), 1);
  std::vector<std::uint32_t> order;
  for (std::uint32_t idx; q.pop(idx);) order.push_back(idx);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{1, 2}));
}

TEST(EdgeQueue, FirstInFirstOutWithinABucket) {
  edge_queue q;
  q.reserve(16);
  for (std::uint32_t idx : {5u, 2u, 9u, 1u}) q.push(idx, 0x0101);
  q.push(7, 0x0001);
  std::vector<std::uint32_t> order;
  for (std::uint32_t idx; q.pop(idx);) order.push_back(idx);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{7, 5, 2, 9, 1}));
}

// Reference: the set of queued pairs with their buckets. Every pop takes a pair of the lightest
// bucket, once. (The order within a bucket is FIFO except that a pair that moved to a lighter
// bucket and comes back to its old one may take the place of its old entry.)
TEST(EdgeQueue, MatchesAReferencePriorityQueueOnRandomOperations) {
  std::mt19937_64 rng(7);
  for (int round = 0; round < 50; ++round) {
    edge_queue q;
    q.reserve(64);
    std::map<std::uint32_t, std::pair<int, long>> queued;  // pair -> (bucket, arrival)
    long arrival = 0;
    for (int step = 0; step < 2000; ++step) {
      if (rng() % 3 != 0) {
        const auto idx = static_cast<std::uint32_t>(rng() % 64);
        const auto bits = static_cast<std::uint16_t>(1 + rng() % 8191);
        q.push(idx, bits);
        const int w = count_basic(bits);
        const auto it = queued.find(idx);
        if (it == queued.end() || it->second.first > w) queued[idx] = {w, arrival++};
      } else {
        std::uint32_t got = 0;
        const bool some = q.pop(got);
        ASSERT_EQ(some, !queued.empty());
        if (!some) continue;
        int lightest = 14;
        for (const auto& [pair, entry] : queued) lightest = std::min(lightest, entry.first);
        const auto it = queued.find(got);
        ASSERT_NE(it, queued.end()) << "round " << round << " step " << step;
        ASSERT_EQ(it->second.first, lightest) << "round " << round << " step " << step;
        queued.erase(it);
      }
      for (std::uint32_t p = 0; p < 64; ++p) {
        const auto it = queued.find(p);
        ASSERT_EQ(q.bucket_of(p), it == queued.end() ? 0 : it->second.first);
      }
    }
    q.clear();
    std::uint32_t idx;
    EXPECT_FALSE(q.pop(idx));
    for (std::uint32_t p = 0; p < 64; ++p) EXPECT_EQ(q.bucket_of(p), 0);
  }
}

// In a closure each revision takes a queued pair, and a pair is queued once however often it is
// refined while it waits: so a full closure revises at most (pairs queued at the start) + (changes)
// pairs, and strictly fewer on networks where some pair is refined twice before its revision.
TEST(EdgeQueue, ClosureRevisesFewerPairsThanItQueuesOnDenseNetworks) {
  bool fewer = false;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    network net = generate({.nodes = 40, .degree = 10.0, .label_size = 6.5, .seed = seed});
    std::uint64_t initial = 0;
    for (int i = 0; i < net.size(); ++i)
      for (int j = i + 1; j < net.size(); ++j) initial += net.at(i, j).bits() != relation::all_bits;
    path_consistency pc;
    const closure_result r = pc.run(net);
    EXPECT_LE(r.revisions, initial + r.changes) << "seed " << seed;
    fewer = fewer || r.revisions < initial + r.changes;
  }
  EXPECT_TRUE(fewer);
}

}  // namespace
}  // namespace maherp::compiler::allen
