// Projected beliefs of multi-slot composites (Monte Carlo: posterior samples of the past and
// rollouts of the chain's future) against the brute-force probability that the current sample
// lies in an instance of the completed timeline, within 4 standard errors.
#include <gtest/gtest.h>

#include <cmath>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;

namespace {

// The evidence followed by `extra` rows without information (every label scored 0, as an ended
// stream is): the brute force over the longer horizon draws the future from the prior.
std::vector<std::vector<double>> with_future(std::vector<std::vector<double>> ev, int extra,
                                             std::size_t labels) {
  for (int k = 0; k < extra; ++k) ev.emplace_back(labels, 0.0);
  return ev;
}

int longest_label(const tables& t) {
  int d = 1;
  for (const auto& l : t.labels)
    if (l.level == 0) d = std::max(d, l.duration.max);
  return d;
}

}  // namespace

TEST(FilterProjectedComposites, MultiSlotByMonteCarloMatchTheBruteForceOverTheCompletedTimeline) {
  std::mt19937_64 rng(411);
  for (int variant = 0; variant < 3; ++variant) {
    const stream_spec sp{.labels = 2, .min_lo = 1, .min_hi = 1, .extra = 1};
    std::vector<stream_spec> specs{sp};
    if (variant == 2) specs.push_back(sp);
    auto t = random_tables(rng, specs);
    const relation_mask eq = equals_mask;
    int hull_max = 4;
    if (variant < 2) {
      // Same-stream chain: x meets y, a hull of 2 to 4 samples.
      add_composite(t, "pair", {{t.streams[0].labels[0]}, {t.streams[0].labels[1]}},
                    {eq, bit(1), bit(8), eq}, 2, hull_max);
    } else {
      // Across streams: stream 1's first label during (or equal to / starting / finishing)
      // stream 0's first.
      hull_max = 2;
      const relation_mask inside = static_cast<relation_mask>(bit(11) | bit(6) | bit(10) | bit(12));
      add_composite(t, "cover", {{t.streams[0].labels[0]}, {t.streams[1].labels[0]}},
                    {eq, inside, converse_mask(inside), eq}, 1, hull_max);
    }
    const int T = variant == 2 ? 3 : 4;
    auto ev = random_evidence(rng, t, T, 1.0);
    // What the rollout covers: every segment of an instance holding T - 1 has ended by then.
    const int future = hull_max + longest_label(t);
    const auto bf = brute_force(t, with_future(ev, future, t.label_count()), true);
    filter_options o;
    o.composite_samples = 4000;
    o.seed = 9;
    if (variant == 1) o.mode = filter_mode::factorised;  // one stream: the same chain
    filter f(t, o);
    for (const auto& row : ev) f.step(row);
    const double p = f.composite_projected(1)[0];
    const double se = f.composite_projected_error(1)[0];
    const double ref = bf_in_instance(t, bf, 0, T - 1);
    SCOPED_TRACE(variant);
    ASSERT_TRUE(std::isfinite(p));
    EXPECT_NEAR(p, ref, 4 * std::max(se, 1.0 / o.composite_samples));
    EXPECT_GT(ref, 0.02);  // the case is not trivial
    EXPECT_GT(se, 0.0);
    // Not the belief in instances as they stand: the exact brute-force value of that differs.
    const auto past = brute_force(t, ev, true);
    EXPECT_GT(std::abs(bf_in_instance(t, past, 0, T - 1) - ref), 0.02);
  }
}
