// step allocates nothing after construction: the global operator new is replaced in this binary
// and counts every allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t n) {
  ++allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace filter_test;

TEST(FilterAllocation, StepAllocatesNothingAfterConstruction) {
  std::mt19937_64 rng(1);
  stream_spec sp;
  sp.labels = 3;
  sp.extra = 6;
  sp.end_weight = 0;  // no stream can end, so all -inf evidence contradicts the model
  auto one = random_tables(rng, {sp});
  add_hard(one, 0, 1, static_cast<relation_mask>(all_relations & ~bit(1)));
  auto two = random_tables(rng, {sp, sp});
  add_soft(two, two.streams[0].labels[0], two.streams[1].labels[1], bit(4), 0.8);
  const auto ev1 = random_evidence(rng, one, 50);
  const auto ev2 = random_evidence(rng, two, 50);
  struct cse {
    const tables* t;
    const std::vector<std::vector<double>>* ev;
    filter_mode m;
  };
  for (const cse& c : {cse{&one, &ev1, filter_mode::automatic}, cse{&two, &ev2, filter_mode::exact},
                       cse{&two, &ev2, filter_mode::factorised}}) {
    filter_options o;
    o.mode = c.m;
    o.history = 100;
    o.lag = 3;  // the on-line fixed-lag Viterbi and its smoothing advance with every step too
    filter f(*c.t, o);
    auto contradicting = (*c.ev)[10];
    for (auto& x : contradicting) x = -std::numeric_limits<double>::infinity();
    const long before = allocations.load();
    double sink = 0;
    for (std::size_t k = 0; k < c.ev->size(); ++k) {
      f.step(k == 20 ? std::span<const double>(contradicting)
                     : std::span<const double>((*c.ev)[k]));
      sink += f.label_posterior(0)[0] + f.log_evidence() + f.end_now_probability(0) +
              f.run_length_posterior(0)[0] + f.stream_ended_probability(0);
      // The fixed-lag smoothing's backward pass runs in its accessor, allocation-free too.
      const auto lagged = f.fixed_lag_posterior(0);
      EXPECT_EQ(lagged.empty(), k < 3);
      if (!lagged.empty()) sink += lagged[0];
    }
    const long after = allocations.load();
    EXPECT_EQ(after - before, 0) << filter_mode_name(c.m);
    EXPECT_FALSE(std::isnan(sink));
    EXPECT_EQ(f.contradictions().size(), 1u);
    EXPECT_FALSE(f.contradiction_notes().empty());
  }
}

// With a multi-slot composite the filter keeps a ring of beliefs for the composite Monte Carlo:
// step still allocates nothing (the estimate itself runs in the accessors).
TEST(FilterAllocation, StepWithCompositeHistoryAllocatesNothing) {
  std::mt19937_64 rng(2);
  stream_spec sp;
  sp.labels = 3;
  sp.extra = 4;
  for (int streams = 1; streams <= 2; ++streams) {
    auto t = random_tables(rng, std::vector<stream_spec>(static_cast<std::size_t>(streams), sp));
    add_composite(t, "pair", {{t.streams[0].labels[0]}, {t.streams[0].labels[1]}},
                  {equals_mask, bit(1), bit(8), equals_mask}, 2, 12);
    const auto ev = random_evidence(rng, t, 40);
    for (filter_mode m : {filter_mode::automatic, filter_mode::factorised}) {
      filter_options o;
      o.mode = m;
      o.history = 64;
      filter f(t, o);
      const long before = allocations.load();
      for (const auto& row : ev) f.step(row);
      EXPECT_EQ(allocations.load() - before, 0) << streams << " " << filter_mode_name(m);
      // The estimate is there when asked for.
      const double p = f.composite_active(1)[0];
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0);
    }
  }
}
