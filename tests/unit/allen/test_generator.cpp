// Tests of the model A generator against its documented properties: pair count, distinct pairs
// spread over all nodes, relation sizes and basic relations with the documented distribution.
#include "maherp/compiler/allen/generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace maherp::compiler::allen {
namespace {

// The constrained pairs i < j of a network (a chosen pair is universal with probability
// ((s-1)/12)^12: below 1e-9 for s = 3, so with s <= 3 every chosen pair is constrained).
std::vector<std::pair<int, int>> constrained(const network& net) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < net.size(); ++i)
    for (int j = i + 1; j < net.size(); ++j)
      if (!net.at(i, j).is_universal()) out.emplace_back(i, j);
  return out;
}

TEST(Generator, ChoosesRoundedNDOverTwoDistinctPairs) {
  // The network stores one relation per pair, so a pair drawn twice would show as fewer pairs.
  for (const auto& [n, d] : std::vector<std::pair<int, double>>{
           {40, 8}, {17, 3.5}, {30, 1}, {101, 9.5}, {12, 10.9}}) {
    for (std::uint64_t seed : {1ull, 2ull, 77ull}) {
      const network net = generate({n, d, 3.0, seed});
      ASSERT_EQ(net.size(), n);
      EXPECT_EQ(constrained(net).size(), static_cast<std::size_t>(std::llround(n * d / 2)))
          << "n=" << n << " d=" << d << " seed=" << seed;
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(net.at(i, i), relation(basic::equals));
        for (int j = 0; j < n; ++j) ASSERT_EQ(net.at(j, i), converse(net.at(i, j)));
      }
    }
  }
  // More pairs asked for than exist: all n(n-1)/2 are constrained.
  EXPECT_EQ(constrained(generate({10, 100, 3.0, 1})).size(), 45u);
  // s = 13: every relation is universal; s = 1: every chosen pair gets exactly one basic relation.
  EXPECT_EQ(generate({10, 100, 13, 1}).constrained_pairs(), 0u);
  const network one = generate({50, 6, 1.0, 4});
  const auto pairs = constrained(one);
  EXPECT_EQ(pairs.size(), 150u);
  for (const auto& [i, j] : pairs) EXPECT_EQ(one.at(i, j).size(), 1) << i << "," << j;
}

TEST(Generator, PairsAreSpreadOverAllNodes) {
  // Each pair is chosen with probability m/M (m = n·d/2 of M = n(n-1)/2), so every node has mean
  // degree (n-1)·m/M = d. Over 200 seeds the mean degree of each node has standard deviation about
  // sqrt(d/200) = 0.2: a bound of 1.2 is 6 standard deviations.
  const int n = 20;
  const double d = 4;
  std::vector<double> degree(n, 0);
  const int seeds = 200;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed)
    for (const auto& [i, j] : constrained(generate({n, d, 3.0, seed}))) {
      degree[static_cast<std::size_t>(i)] += 1.0 / seeds;
      degree[static_cast<std::size_t>(j)] += 1.0 / seeds;
    }
  for (int k = 0; k < n; ++k) EXPECT_NEAR(degree[static_cast<std::size_t>(k)], d, 1.2) << "node " << k;
}

TEST(Generator, RelationSizeHasMeanS) {
  // A chosen pair's relation: one uniform basic relation plus each of the 12 others with
  // probability p = (s-1)/12. Its size is 1 + Binomial(12, p): mean s, variance 12 p (1-p); each
  // basic relation is in it with probability q = 1/13 + (12/13) p. A universal relation (chance
  // u = p^12) cannot be told from an unchosen pair, so the expectations are conditioned on
  // "not universal": mean (s - 13 u) / (1 - u), frequency (q - u) / (1 - u). Bounds: 5 standard
  // deviations of the mean over all pairs of 30 seeds.
  for (const double s : {2.0, 4.0, 6.5, 10.0}) {
    const double p = (s - 1) / 12, u = std::pow(p, 12), q = 1.0 / 13 + 12.0 / 13 * p;
    double sum = 0;
    std::size_t count = 0;
    std::vector<double> hits(13, 0);
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const network net = generate({60, 10, s, seed});
      for (int i = 0; i < 60; ++i)
        for (int j = i + 1; j < 60; ++j) {
          const relation r = net.at(i, j);
          if (r.is_universal()) continue;
          sum += r.size();
          ++count;
          for (basic b : r) hits[static_cast<std::size_t>(b)] += 1;
        }
    }
    const double total = 30 * 300, n = static_cast<double>(count);
    EXPECT_NEAR(n, total * (1 - u), 5 * std::sqrt(total * u * (1 - u)) + 0.5) << "s=" << s;
    const double mean = sum / n;
    EXPECT_NEAR(mean, (s - 13 * u) / (1 - u), 5 * std::sqrt(12 * p * (1 - p) / n)) << "s=" << s;
    const double qc = (q - u) / (1 - u);
    for (int b = 0; b < 13; ++b)
      EXPECT_NEAR(hits[static_cast<std::size_t>(b)] / n, qc, 5 * std::sqrt(qc * (1 - qc) / n))
          << "s=" << s << " basic relation " << b;
  }
}

TEST(Generator, DeterministicAndSeedDependent) {
  EXPECT_EQ(generate({100, 10, 6.5, 5}), generate({100, 10, 6.5, 5}));
  EXPECT_NE(generate({100, 10, 6.5, 5}), generate({100, 10, 6.5, 6}));
  EXPECT_EQ(describe(model_a{100, 10, 6.5, 3}), "A(n=100,d=10,s=6.5) seed=3");
}

}  // namespace
}  // namespace maherp::compiler::allen
