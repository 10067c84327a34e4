// Tests of path consistency and of the complete search against brute force.
#include "maherp/compiler/allen/generator.hpp"
#include "maherp/compiler/allen/solver.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <random>

#include "reference.hpp"

namespace maherp::compiler::allen {
namespace {

reference::brute_network to_brute(const network& net) {
  reference::brute_network b;
  b.n = net.size();
  for (int i = 0; i < b.n; ++i)
    for (int j = 0; j < b.n; ++j) b.m.push_back(net.at(i, j).bits());
  return b;
}

// A random network: each pair constrained with probability `density`, by a random non-empty
// relation whose size is about `size`.
network random_network(std::mt19937& rng, int n, double density, double size) {
  network net(n);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (u(rng) >= density) continue;
      relation r(static_cast<basic>(rng() % 13));
      for (int b = 0; b < 13; ++b)
        if (u(rng) < (size - 1) / 12) r |= static_cast<basic>(b);
      net.set(i, j, r);
    }
  return net;
}

network allen_1983() {
  using enum basic;
  network net(4);  // A=0 B=1 C=2 D=3
  net.set(0, 2, relation(finishes) | finished_by);
  net.set(3, 0, relation(starts) | meets);
  net.set(3, 2, relation(starts) | meets);
  net.set(0, 1, relation(during) | contains);
  net.set(1, 2, relation(during) | contains);
  net.set(3, 1, relation(overlaps));
  return net;
}

// Every pair of the scenario is basic, lies in the input relation, and a brute-force check finds
// the atomic network realisable.
void expect_witness(const network& input, const network& scenario) {
  ASSERT_EQ(scenario.size(), input.size());
  ASSERT_TRUE(scenario.is_atomic());
  for (int i = 0; i < input.size(); ++i)
    for (int j = 0; j < input.size(); ++j)
      if (i != j) ASSERT_TRUE(input.at(i, j).includes(scenario.at(i, j)));
  if (input.size() <= 6) {
    EXPECT_TRUE(reference::brute_force_consistent(to_brute(scenario)));
  }
}

TEST(Closure, TransitivityOfBefore) {
  network net(3);
  net.set(0, 1, basic::before);
  net.set(1, 2, basic::before);
  const auto r = close(net);
  EXPECT_TRUE(r.consistent);
  EXPECT_EQ(net.at(0, 2), relation(basic::before));
  EXPECT_EQ(net.at(2, 0), relation(basic::after));
}

// The emptied edge lies in the only inconsistent part of the network, and its triangle is the
// conflict: the relation of (from, to) shares nothing with the composition through `via`.
TEST(Closure, ReportsTheEmptiedEdge) {
  // Intervals 0 and 1 consistent (0 before 1), unrelated to 2, 3, 4, which form a cycle of
  // `before`. Universal pairs stay universal (the composition of `any` with a non-empty relation
  // is `any`), so closure can only empty a pair of {2, 3, 4}.
  network net(5);
  net.set(0, 1, basic::before);
  net.set(2, 3, basic::before);
  net.set(3, 4, basic::before);
  net.set(4, 2, basic::before);
  const network input = net;
  const auto r = close(net);
  ASSERT_FALSE(r.consistent);
  EXPECT_LT(r.empty.from, r.empty.to);
  const auto in_cycle = [](int v) { return v >= 2 && v <= 4; };
  EXPECT_TRUE(in_cycle(r.empty.from)) << r.empty.from;
  EXPECT_TRUE(in_cycle(r.empty.to)) << r.empty.to;
  ASSERT_TRUE(in_cycle(r.via)) << r.via;
  EXPECT_EQ(r.empty.from + r.empty.to + r.via, 2 + 3 + 4);  // the third interval of the cycle
  // Each relation of the cycle is basic, so closure refined nothing before the conflict.
  const relation through = compose(input.at(r.empty.from, r.via), input.at(r.via, r.empty.to));
  EXPECT_TRUE((input.at(r.empty.from, r.empty.to) & through).is_empty());
}

TEST(Closure, DiagonalWithoutEqualsIsInconsistent) {
  network net(2);
  net.constrain(1, 1, basic::before);
  EXPECT_FALSE(close(net).consistent);
}

TEST(Closure, ResultIsClosedAndSound) {
  // Closed: no triangle refines further. Sound: every brute-force solution survives.
  std::mt19937 rng(42);
  for (int k = 0; k < 150; ++k) {
    const network input = random_network(rng, 5, 0.7, 4);
    network net = input;
    const auto r = close(net);
    std::vector<double> sol;
    const bool truth = reference::brute_force_consistent(to_brute(input), &sol);
    if (truth) ASSERT_TRUE(r.consistent);
    if (!r.consistent) continue;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int m = 0; m < 5; ++m) {
          if (i == j || j == m || i == m) continue;
          ASSERT_TRUE(compose(net.at(i, j), net.at(j, m)).includes(net.at(i, m)));
        }
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        ASSERT_TRUE(input.at(i, j).includes(net.at(i, j)));
        ASSERT_EQ(net.at(j, i), converse(net.at(i, j)));
        if (truth && i != j) {
          const auto b =
              reference::relation_of(sol[2 * i], sol[2 * i + 1], sol[2 * j], sol[2 * j + 1]);
          ASSERT_TRUE(net.at(i, j).contains(static_cast<basic>(b)));
        }
      }
  }
}

// The closure kernels this processor runs (portable always).
std::vector<closure_kernel> available_kernels() {
  std::vector<closure_kernel> out;
  for (const auto k : {closure_kernel::portable, closure_kernel::avx2, closure_kernel::avx512})
    if (path_consistency::kernel_available(k)) out.push_back(k);
  return out;
}

// Algebraic closure the slow way (PC-1): sweep every triangle until nothing changes. The closure
// is the greatest fixpoint, so any correct propagation order reaches exactly this network.
bool naive_closure(network& net) {
  const int n = net.size();
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          if (i == j || j == k || i == k) continue;
          const relation r = net.at(i, k) & compose(net.at(i, j), net.at(j, k));
          if (r == net.at(i, k)) continue;
          if (r.is_empty()) return false;
          net.set(i, k, r);
          changed = true;
        }
  }
  return true;
}

TEST(Closure, EqualsTheNaiveFixpoint) {
  std::mt19937 rng(7);
  int consistent = 0, inconsistent = 0;
  for (int k = 0; k < 400; ++k) {
    const int n = 4 + static_cast<int>(rng() % 9);  // 4..12 intervals
    const network input = random_network(rng, n, k % 2 ? 0.5 : 0.9, k % 3 ? 6.5 : 3.0);
    network ours = input, slow = input;
    const bool pc = close(ours).consistent;
    ASSERT_EQ(pc, naive_closure(slow)) << "case " << k;
    for (const closure_kernel kernel : available_kernels()) {
      network other = input;
      path_consistency p;
      ASSERT_TRUE(p.use_kernel(kernel));
      ASSERT_EQ(p.run(other).consistent, pc) << "case " << k;
      if (pc) ASSERT_EQ(other, slow) << "case " << k << " kernel " << static_cast<int>(kernel);
    }
    if (pc) {
      ASSERT_EQ(ours, slow) << "case " << k;
      ++consistent;
    } else {
      ++inconsistent;
    }
  }
  EXPECT_GT(consistent, 50);
  EXPECT_GT(inconsistent, 50);
  // Sparse networks: closure revises mostly universal rows there (its other loop).
  for (int k = 0; k < 40; ++k) {
    const network input = random_network(rng, 40, 0.02 + 0.002 * k, k % 2 ? 6.5 : 2.0);
    network ours = input, slow = input;
    const bool pc = close(ours).consistent;
    ASSERT_EQ(pc, naive_closure(slow)) << "sparse case " << k;
    if (pc) ASSERT_EQ(ours, slow) << "sparse case " << k;
    for (const closure_kernel kernel : available_kernels()) {
      network other = input;
      path_consistency p;
      ASSERT_TRUE(p.use_kernel(kernel));
      ASSERT_EQ(p.run(other).consistent, pc) << "sparse case " << k;
      if (pc) ASSERT_EQ(other, slow) << "sparse case " << k;
    }
  }
}

TEST(Closure, IncrementalEqualsFull) {
  std::mt19937 rng(4);
  for (int k = 0; k < 100; ++k) {
    network a = random_network(rng, 12, 0.5, 6);
    if (!close(a).consistent) continue;
    network b = a;
    const relation extra(static_cast<basic>(rng() % 13));
    a.constrain(2, 7, extra);
    b.constrain(2, 7, extra);
    path_consistency pc;
    const edge e{2, 7};
    std::vector<trail_entry> trail;
    const network before = b;
    const auto inc = pc.run(b, std::span<const edge>(&e, 1), &trail);
    const auto full = close(a);
    ASSERT_EQ(inc.consistent, full.consistent);
    if (full.consistent) ASSERT_EQ(a, b);
    undo(b, trail, 0);
    // the trail does not record the caller's own change of (2,7)
    network expected = before;
    ASSERT_EQ(b, expected);
  }
}

// Each vector kernel (AVX2, AVX-512) against the portable loop: the same closure, revision for
// revision, on full and incremental closures of sizes around the 16- and 32-pair blocks, and the
// same trail. All are also compared with the naive fixpoint above.
void vector_kernel_matches_portable(closure_kernel kernel) {
  // A skip, not a pass: CTest lists it as "Skipped" and GoogleTest prints the reason.
  if (!path_consistency::kernel_available(kernel))
    GTEST_SKIP() << "the " << kernel_name(kernel)
                 << " closure kernel is not available on this processor (or build): its comparison "
                    "with the portable loop did not run";
  std::mt19937 rng(11 + static_cast<unsigned>(kernel));
  int inconsistent = 0, consistent = 0;
  for (int k = 0; k < 300; ++k) {
    static constexpr int sizes[] = {2, 3, 5, 15, 16, 17, 31, 32, 33, 47, 63, 64, 65, 97};
    const int n = sizes[k % 14];
    const double density = k % 4 == 0 ? 0.05 : (k % 4 == 1 ? 0.2 : (k % 4 == 2 ? 0.5 : 0.9));
    const network input = random_network(rng, n, density, k % 3 ? 6.5 : 3.0);
    network vec = input, port = input;
    path_consistency pv, pp;
    ASSERT_TRUE(pv.use_kernel(kernel));
    ASSERT_TRUE(pp.use_kernel(closure_kernel::portable));
    const auto rv = pv.run(vec), rp = pp.run(port);
    ASSERT_EQ(rv.consistent, rp.consistent) << "case " << k;
    ASSERT_EQ(rv.revisions, rp.revisions) << "case " << k;
    ASSERT_EQ(rv.changes, rp.changes) << "case " << k;
    if (!rv.consistent) {
      ASSERT_EQ(rv.empty, rp.empty) << "case " << k;
      ASSERT_EQ(rv.via, rp.via) << "case " << k;
      ++inconsistent;
      continue;
    }
    ++consistent;
    ASSERT_EQ(vec, port) << "case " << k;
    if (n < 3) continue;
    // an incremental closure from a random refinement of one pair, with its trail
    const int i = static_cast<int>(rng() % static_cast<unsigned>(n));
    const int j = (i + 1 + static_cast<int>(rng() % static_cast<unsigned>(n - 1))) % n;
    const relation r = vec.at(i, j);
    relation keep;
    for (basic b : r)
      if (keep.is_empty() || rng() % 2) keep = keep | relation(b);
    vec.set(i, j, keep);
    port.set(i, j, keep);
    const edge e{i, j};
    std::vector<trail_entry> tv, tp;
    const auto iv = pv.run(vec, std::span<const edge>(&e, 1), &tv);
    const auto ip = pp.run(port, std::span<const edge>(&e, 1), &tp);
    ASSERT_EQ(iv.consistent, ip.consistent) << "case " << k;
    ASSERT_EQ(iv.revisions, ip.revisions) << "case " << k;
    ASSERT_EQ(iv.empty, ip.empty) << "case " << k;
    ASSERT_EQ(iv.via, ip.via) << "case " << k;
    ASSERT_EQ(vec, port) << "case " << k;
    ASSERT_EQ(tv.size(), tp.size()) << "case " << k;
    for (std::size_t t = 0; t < tv.size(); ++t) {
      ASSERT_EQ(tv[t].index, tp[t].index) << "case " << k << " entry " << t;
      ASSERT_EQ(tv[t].old_bits, tp[t].old_bits) << "case " << k << " entry " << t;
    }
  }
  EXPECT_GT(consistent, 60);
  EXPECT_GT(inconsistent, 30);
}

TEST(Closure, Avx2KernelMatchesPortable) {
  vector_kernel_matches_portable(closure_kernel::avx2);
}

TEST(Closure, Avx512KernelMatchesPortable) {
  vector_kernel_matches_portable(closure_kernel::avx512);
}

TEST(Solver, Allen1983IsPathConsistentButInconsistent) {
  const network net = allen_1983();
  network closed = net;
  ASSERT_TRUE(close(closed).consistent);
  EXPECT_EQ(closed.at(0, 2), relation(basic::finishes) | basic::finished_by);  // closure keeps f|fi
  EXPECT_FALSE(reference::brute_force_consistent(to_brute(net)));
  for (split_class c : {split_class::ord_horn, split_class::convex, split_class::basic}) {
    search_options o;
    o.split = c;
    const auto r = solve(net, o);
    EXPECT_TRUE(r.root.consistent);
    EXPECT_EQ(r.result, verdict::inconsistent);
  }
  EXPECT_EQ(close_only(net).result, verdict::consistent);
}

TEST(Solver, OrdHornNetworksAreDecidedByClosure) {
  // Nebel & Bürckert: closure decides networks of ORD-Horn relations.
  std::mt19937 rng(17);
  std::vector<relation> horn;
  for (unsigned x = 1; x < 8192; ++x)
    if (relation r{static_cast<std::uint16_t>(x)}; is_ord_horn(r) && r.size() <= 4)
      horn.push_back(r);
  int inconsistent = 0;
  for (int k = 0; k < 300; ++k) {
    network net(5);
    for (int i = 0; i < 5; ++i)
      for (int j = i + 1; j < 5; ++j)
        if (rng() % 4 != 0) net.set(i, j, horn[rng() % horn.size()]);
    network closed = net;
    const bool pc = close(closed).consistent;
    const bool truth = reference::brute_force_consistent(to_brute(net));
    ASSERT_EQ(pc, truth);
    if (!truth) ++inconsistent;
  }
  EXPECT_GT(inconsistent, 20);
}

TEST(Solver, AgreesWithBruteForceOnRandomNetworks) {
  std::mt19937 rng(2024);
  int consistent = 0, inconsistent = 0, pc_wrong = 0;
  for (int k = 0; k < 1500; ++k) {
    const int n = 3 + static_cast<int>(rng() % 3);  // 3..5 intervals
    const network net = random_network(rng, n, 0.8, k % 2 ? 3.0 : 5.0);
    const bool truth = reference::brute_force_consistent(to_brute(net));
    for (split_class c : {split_class::ord_horn, split_class::convex, split_class::basic}) {
      search_options o;
      o.split = c;
      // look-ahead as by default (from the first failure), none, one candidate from the root,
      // switched on after 2 failures, or only at the root
      o.lookahead = k % 5 == 1 ? 0 : k % 5 == 2 ? 1 : 16;
      if (k % 5 == 2) o.lookahead_after = 0;
      if (k % 5 == 3) o.lookahead_after = 2;
      if (k % 5 == 4) o.lookahead_depth = 1;
      const auto r = solve(net, o);
      ASSERT_EQ(r.result == verdict::consistent, truth)
          << "split " << static_cast<int>(c) << " case " << k;
      if (truth) expect_witness(net, r.scenario);
      // The search's root closure is path consistency: the naive fixpoint's verdict.
      if (c == split_class::ord_horn) {
        network slow = net;
        ASSERT_EQ(r.root.consistent, naive_closure(slow)) << "case " << k;
        if (!truth && r.root.consistent) ++pc_wrong;
      }
      // Path consistency never rejects a consistent network.
      if (truth) ASSERT_TRUE(r.root.consistent) << "case " << k;
    }
    truth ? ++consistent : ++inconsistent;
  }
  EXPECT_GT(consistent, 200);
  EXPECT_GT(inconsistent, 200);
  // The cases where closure alone is wrong (path consistent, yet inconsistent by brute force;
  // rare on 3 to 5 intervals, see Allen1983IsPathConsistentButInconsistent for one) are asserted
  // above case by case: the root closure agrees with the naive fixpoint, the verdict with brute
  // force.
  RecordProperty("closure_incomplete_cases", pc_wrong);
}

TEST(Solver, RestartsKeepTheVerdict) {
  // A restart after every failed branch (base 1) on small networks, checked against brute force;
  // then model A networks near the hard region, against the search without restarts.
  std::mt19937 rng(31);
  search_options with;
  with.restart_base = 1;
  with.lookahead = 0;  // restarts count failed branches, which look-ahead mostly avoids
  std::uint64_t restarts = 0;
  for (int k = 0; k < 600; ++k) {
    const network net = random_network(rng, 3 + static_cast<int>(rng() % 3), 0.9, 5.0);
    const auto r = solve(net, with);
    ASSERT_EQ(r.result == verdict::consistent, reference::brute_force_consistent(to_brute(net)))
        << "case " << k;
    if (r.result == verdict::consistent) expect_witness(net, r.scenario);
    restarts += r.stats.restarts;
  }
  with.restart_base = 2;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const network net = generate({30, 10.0, 6.5, seed});
    const auto r = solve(net, with);
    ASSERT_EQ(r.result, solve(net).result) << "seed " << seed;
    restarts += r.stats.restarts;
  }
  EXPECT_GT(restarts, 0u);
}

// A network of n intervals with a planted solution: random endpoints (small integers, so that
// equal endpoints and thus every relation occur), each pair constrained with probability
// `density` by the planted relation plus random other basic relations. Consistent by construction.
network planted_network(std::mt19937& rng, int n, double density, double extra) {
  std::vector<int> s(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    s[static_cast<std::size_t>(i)] = static_cast<int>(rng() % 12);
    e[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i)] + 1 + static_cast<int>(rng() % 6);
  }
  std::uniform_real_distribution<double> u(0, 1);
  network net(n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (u(rng) >= density) continue;
      const int b = reference::relation_of(s[static_cast<std::size_t>(i)], e[static_cast<std::size_t>(i)],
                                           s[static_cast<std::size_t>(j)], e[static_cast<std::size_t>(j)]);
      relation r(static_cast<basic>(b));
      for (int x = 0; x < 13; ++x)
        if (u(rng) < extra) r |= static_cast<basic>(x);
      net.set(i, j, r);
    }
  return net;
}

void expect_valid_witness(const network& net, const solve_result& r) {
  ASSERT_TRUE(r.scenario.is_atomic());
  network s = r.scenario;
  ASSERT_TRUE(close(s).consistent);
  ASSERT_EQ(s, r.scenario);  // an atomic closed network is consistent (basic relations are ORD-Horn)
  for (int i = 0; i < net.size(); ++i)
    for (int j = 0; j < net.size(); ++j) ASSERT_TRUE(net.at(i, j).includes(r.scenario.at(i, j)));
}

TEST(Solver, LargerNetworksWithKnownAnswers) {
  // Planted solutions: the verdict must be consistent, with a valid witness.
  std::mt19937 rng(99);
  for (int k = 0; k < 30; ++k) {
    const network net = planted_network(rng, 30, k % 2 ? 0.3 : 0.9, k % 3 ? 0.45 : 0.2);
    const auto r = solve(net);
    ASSERT_EQ(r.result, verdict::consistent) << "case " << k;
    expect_valid_witness(net, r);
  }
  // The same with Allen's path-consistent but inconsistent network on four of the intervals
  // (unconstrained against the others): the verdict must be inconsistent, though closure alone
  // finds no empty relation.
  const network allen = allen_1983();
  for (int k = 0; k < 30; ++k) {
    network net = planted_network(rng, 30, 0.3, 0.45);
    std::vector<int> at(30);
    for (int i = 0; i < 30; ++i) at[static_cast<std::size_t>(i)] = i;
    std::shuffle(at.begin(), at.end(), rng);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 30; ++b)
        if (b != at[static_cast<std::size_t>(a)]) net.set(at[static_cast<std::size_t>(a)], b, relation::universal());
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (a != b) net.set(at[static_cast<std::size_t>(a)], at[static_cast<std::size_t>(b)], allen.at(a, b));
    const auto r = solve(net);
    EXPECT_TRUE(r.root.consistent) << "case " << k;
    ASSERT_EQ(r.result, verdict::inconsistent) << "case " << k;
  }
  // Random networks: whatever the verdict, a consistent one has a valid witness.
  int consistent = 0;
  for (int k = 0; k < 30; ++k) {
    const network net = random_network(rng, 30, 0.3, 6.5);
    const auto r = solve(net);
    ASSERT_NE(r.result, verdict::unknown);
    if (r.result == verdict::consistent) {
      expect_valid_witness(net, r);
      ++consistent;
    }
  }
  EXPECT_GT(consistent, 0);
}

// The networks that the `maherp allen --generate` round-trip tests decide (tests/unit/allen/
// CMakeLists.txt), decided here by brute force: their expected verdicts.
TEST(Solver, GeneratedNetworksOfTheCliTests) {
  EXPECT_FALSE(reference::brute_force_consistent(to_brute(generate({6, 5, 3, 1}))));
  EXPECT_TRUE(reference::brute_force_consistent(to_brute(generate({6, 3, 6.5, 4}))));
}

TEST(Solver, TimeLimitGivesUnknown) {
  // Allen's network needs a search node beyond the root; a limit already passed stops there.
  search_options o;
  o.lookahead = 0;
  o.time_limit_seconds = 1e-12;
  EXPECT_EQ(solve(allen_1983(), o).result, verdict::unknown);
  o.time_limit_seconds = 0;
  EXPECT_EQ(solve(allen_1983(), o).result, verdict::inconsistent);
}

TEST(Solver, LookaheadProbesAndForces) {
  // On model A networks near the hard region the look-ahead probes at every node and, on most
  // networks, fixes some relations without branching; verdicts equal the plain search's. By
  // default it starts at the first failed branch (with a restart): a search without one never
  // probes, one with one always does; from the root (lookahead_after = 0) it probes at once.
  search_options plain, from_root;
  plain.lookahead = 0;
  from_root.lookahead_after = 0;
  std::uint64_t forced = 0;
  int started = 0, not_needed = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    // near the hard region, and every fourth an easy network (d = 4)
    const double d = seed % 4 == 0 ? 4.0 : 9.0 + static_cast<double>(seed % 3);
    const network net = generate({30, d, 6.5, seed});
    const auto with = solve(net);
    const auto root = solve(net, from_root);
    ASSERT_EQ(with.result, solve(net, plain).result) << "seed " << seed;
    ASSERT_EQ(root.result, with.result) << "seed " << seed;
    if (with.stats.nodes > 1 && with.stats.backtracks == 0) {
      EXPECT_EQ(with.stats.probes, 0u) << "seed " << seed;
      ++not_needed;
    }
    if (with.stats.backtracks > 0) {
      EXPECT_GT(with.stats.probes, 0u) << "seed " << seed;
      ++started;
    }
    if (root.stats.nodes > 1) EXPECT_GT(root.stats.probes, 0u) << "seed " << seed;
    forced += root.stats.forced;
  }
  EXPECT_GT(forced, 0u);
  EXPECT_GT(started, 0);
  EXPECT_GT(not_needed, 0);
}

TEST(Solver, NodeLimitGivesUnknown) {
  std::mt19937 rng(5);
  search_options o;
  o.split = split_class::basic;
  o.node_limit = 1;
  int unknown = 0;
  for (int k = 0; k < 20; ++k) {
    const network net = random_network(rng, 8, 1.0, 8);
    if (solve(net, o).result == verdict::unknown) ++unknown;
  }
  EXPECT_GT(unknown, 0);
}

// A set cancellation flag stops the search at its first node with verdict::unknown; the same
// search with the flag clear decides every network.
TEST(Solver, CancelFlagGivesUnknownAtOnce) {
  std::mt19937 rng(5);
  search_options o;
  o.split = split_class::basic;
  std::atomic<bool> cancel{true};
  int searched = 0;
  for (int k = 0; k < 20; ++k) {
    const network net = random_network(rng, 8, 1.0, 8);
    o.cancel = nullptr;
    const auto free_run = solve(net, o);
    EXPECT_NE(free_run.result, verdict::unknown);
    if (free_run.stats.nodes == 0) continue;  // closure alone decided it: no search to stop
    ++searched;
    o.cancel = &cancel;
    const auto stopped = solve(net, o);
    EXPECT_EQ(stopped.result, verdict::unknown);
    EXPECT_LE(stopped.stats.nodes, 1u);
  }
  EXPECT_GT(searched, 0);
}

// The kernel changes only the speed: every available one gives the same search, node for node
// and revision for revision, and the same witness (model A networks around the hard region).
TEST(Solver, EveryKernelGivesTheSameSearch) {
  const auto kernels = available_kernels();
  int consistent = 0, inconsistent = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const network net = generate({40, 8.0 + 0.25 * static_cast<double>(seed % 8), 6.5, seed});
    search_options base;
    base.kernel = closure_kernel::portable;
    const auto ref = solve(net, base);
    ASSERT_NE(ref.result, verdict::unknown);
    (ref.result == verdict::consistent ? consistent : inconsistent)++;
    for (const closure_kernel k : kernels) {
      search_options o;
      o.kernel = k;
      const auto r = solve(net, o);
      ASSERT_EQ(r.result, ref.result) << "seed " << seed;
      ASSERT_EQ(r.stats.nodes, ref.stats.nodes) << "seed " << seed;
      ASSERT_EQ(r.stats.revisions, ref.stats.revisions) << "seed " << seed;
      ASSERT_EQ(r.stats.changes, ref.stats.changes) << "seed " << seed;
      ASSERT_EQ(r.stats.probes, ref.stats.probes) << "seed " << seed;
      ASSERT_EQ(r.scenario, ref.scenario) << "seed " << seed;
    }
  }
  EXPECT_GT(consistent, 0);
  EXPECT_GT(inconsistent, 0);
  EXPECT_EQ(kernel_from_name("avx2"), closure_kernel::avx2);
  EXPECT_EQ(kernel_from_name("AVX2"), std::nullopt);
  EXPECT_EQ(kernel_name(closure_kernel::avx512), "avx512");
}

}  // namespace
}  // namespace maherp::compiler::allen
