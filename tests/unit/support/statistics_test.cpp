// The descriptive statistics against hand-computed values, and every input for which a value is
// undefined (empty, one value, constant input).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "maherp/runtime/statistics.hpp"

namespace {

namespace rt = maherp::runtime;
using v = std::vector<double>;

TEST(statistics, mean_and_population_sd) {
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 40 / 8 = 5; squared deviations 9+1+1+1+0+0+4+16 = 32,
  // 32 / 8 = 4 -> sd 2 (the sample sd would be sqrt(32 / 7) = 2.138).
  const auto m = rt::mean_and_population_sd(v{2, 4, 4, 4, 5, 5, 7, 9});
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->mean, 5.0);
  EXPECT_DOUBLE_EQ(m->sd, 2.0);
  EXPECT_EQ(m->count, 8u);
  EXPECT_DOUBLE_EQ(*rt::mean(v{1, 2, 6}), 3.0);
}

TEST(statistics, mean_and_sd_of_no_values_or_one) {
  EXPECT_FALSE(rt::mean(v{}));
  EXPECT_FALSE(rt::mean_and_population_sd(v{}));
  const auto one = rt::mean_and_population_sd(v{-3.5});
  ASSERT_TRUE(one);
  EXPECT_EQ(one->mean, -3.5);
  EXPECT_EQ(one->sd, 0.0);
}

TEST(statistics, rmse) {
  // Differences 1, 2, 2, 5: squares 1 + 4 + 4 + 25 = 34 -> sqrt(34 / 4).
  const v x{1, 2, 3, 4}, y{2, 4, 5, 9};
  ASSERT_TRUE(rt::rmse(x, y));
  EXPECT_NEAR(*rt::rmse(x, y), std::sqrt(8.5), 1e-15);
  EXPECT_EQ(*rt::rmse(x, x), 0.0);
  EXPECT_NEAR(*rt::rmse(v{3}, v{-1}), 4.0, 1e-15);
  // Only the common length counts: {1, 2} against {2, 4}.
  EXPECT_NEAR(*rt::rmse(v{1, 2}, y), std::sqrt(2.5), 1e-15);
  EXPECT_FALSE(rt::rmse(v{}, v{}));
  EXPECT_FALSE(rt::rmse(x, v{}));
}

TEST(statistics, pooled_rmse_is_not_the_mean_of_window_rmses) {
  // Window A: errors 0, 0 (RMSE 0); window B: errors 3, 3, 3, 3 (RMSE 3). Pooled over the six
  // samples: sqrt(36 / 6) = sqrt(6) = 2.449; the mean of the two window RMSEs would be 1.5.
  rt::pooled_rmse p;
  EXPECT_FALSE(p.value());
  p.add(1, 1);
  p.add(2, 2);
  for (int i = 0; i < 4; ++i) p.add(5, 2);
  EXPECT_EQ(p.count(), 6u);
  ASSERT_TRUE(p.value());
  EXPECT_NEAR(*p.value(), std::sqrt(6.0), 1e-15);
}

TEST(statistics, pearson_correlation) {
  // x = 1..4, y = 2, 4, 5, 9: means 2.5 and 5; sxy = 11, sxx = 5, syy = 26 -> 11 / sqrt(130).
  const v x{1, 2, 3, 4}, y{2, 4, 5, 9};
  ASSERT_TRUE(rt::pearson_correlation(x, y));
  EXPECT_NEAR(*rt::pearson_correlation(x, y), 11.0 / std::sqrt(130.0), 1e-15);
  EXPECT_NEAR(*rt::pearson_correlation(y, x), 11.0 / std::sqrt(130.0), 1e-15);
  EXPECT_NEAR(*rt::pearson_correlation(x, v{4, 3, 2, 1}), -1.0, 1e-15);
  // A perfect line stays within [-1, 1] however it rounds.
  const v line{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  const auto r = rt::pearson_correlation(line, line);
  ASSERT_TRUE(r);
  EXPECT_LE(*r, 1.0);
  EXPECT_NEAR(*r, 1.0, 1e-15);
}

TEST(statistics, pearson_correlation_undefined) {
  const v x{1, 2, 3, 4};
  EXPECT_FALSE(rt::pearson_correlation(v{}, v{}));
  EXPECT_FALSE(rt::pearson_correlation(v{1}, v{2}));
  EXPECT_FALSE(rt::pearson_correlation(x, v{3, 3, 3, 3}));
  EXPECT_FALSE(rt::pearson_correlation(v{3, 3, 3, 3}, x));
  // A signal that barely moves: the population sd of {1, 1, 1, 1.0001} is
  // sqrt(3 * 0.000025² + 0.000075²) / 2 = 4.33e-5, below 1e-4 and above 1e-5.
  const v still{1, 1, 1, 1.0001};
  EXPECT_FALSE(rt::pearson_correlation(still, x, 1e-4));
  EXPECT_FALSE(rt::pearson_correlation(x, still, 1e-4));
  ASSERT_TRUE(rt::pearson_correlation(still, x, 1e-5));
  // still is x's 4th value raised alone: sxy = 0.0001 * 1.5, sxx = 0.0001² * 0.75, syy = 5.
  EXPECT_NEAR(*rt::pearson_correlation(still, x, 1e-5), 1.5 / std::sqrt(0.75 * 5), 1e-9);
}

TEST(statistics, wilson_interval) {
  // 8 of 10 at z = 1.96: p = 0.8, z² = 3.8416; centre 0.8 + 3.8416 / 20 = 0.99208, half-width
  // 1.96 sqrt(0.016 + 0.009604), divisor 1.38416: the published [0.4902, 0.9433].
  const double half = 1.96 * std::sqrt(0.016 + 0.009604);
  const auto ci = rt::wilson_interval(8, 10);
  ASSERT_TRUE(ci);
  EXPECT_NEAR(ci->low, (0.99208 - half) / 1.38416, 1e-12);
  EXPECT_NEAR(ci->high, (0.99208 + half) / 1.38416, 1e-12);
  EXPECT_NEAR(ci->low, 0.4902, 1e-4);
  EXPECT_NEAR(ci->high, 0.9433, 1e-4);
  // 15 of 15: the upper end is exactly 1, the lower 15 / (15 + 3.8416) = 0.7961.
  const auto all = rt::wilson_interval(15, 15);
  ASSERT_TRUE(all);
  EXPECT_DOUBLE_EQ(all->high, 1.0);
  EXPECT_NEAR(all->low, 15 / (15 + 1.96 * 1.96), 1e-12);
  // 0 of 5 mirrors 5 of 5.
  const auto none = rt::wilson_interval(0, 5), five = rt::wilson_interval(5, 5);
  ASSERT_TRUE(none && five);
  EXPECT_DOUBLE_EQ(none->low, 0.0);
  EXPECT_NEAR(none->high, 1 - five->low, 1e-12);
  // z = 1 (68 %) gives a narrower interval than z = 1.96.
  const auto narrow = rt::wilson_interval(8, 10, 1.0);
  ASSERT_TRUE(narrow);
  EXPECT_GT(narrow->low, ci->low);
  EXPECT_LT(narrow->high, ci->high);
  EXPECT_FALSE(rt::wilson_interval(0, 0));
}

}  // namespace
