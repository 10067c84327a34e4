// Scoring along a trajectory (predictor_scoring.hpp) against closed forms: constant velocity on a
// line and on a parabola, a classifier whose head ignores its input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"
#include "maherp/runtime/predictor_scoring.hpp"

namespace {

using namespace maherp::runtime;

model_file cv_file(int W, int P) {
  model_file m;
  m.metadata["architecture"] = std::string(constant_velocity_name);
  m.metadata["labels"] = json_string_list({"up", "down"});
  m.metadata["channels"] = json_string_list({"q1", "q2", "q3"});
  m.metadata["window"] = std::to_string(W);
  m.metadata["horizon"] = std::to_string(P);
  std::vector<float> cov(18, 0.0f);
  for (int l = 0; l < 2; ++l)
    for (int j = 0; j < 3; ++j) cov[l * 9 + j * 4] = 1.0f;
  m.put("residual_covariance", {2, 3, 3}, cov);
  return m;
}

TEST(ForecastAlong, ConstantVelocityOnAParabola) {
  // x_j(t) = c_j t^2: from the last sample t0 and the difference c_j (2 t0 - 1), the forecast of
  // step m is c_j (t0^2 + m (2 t0 - 1)), short of c_j (t0 + m)^2 by c_j m (m + 1) exactly.
  const int W = 4, P = 3, T = 20, stride = 2;
  const double c[3] = {1e-4, -2e-4, 5e-5};
  std::vector<double> x(T * 3);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < 3; ++j) x[t * 3 + j] = c[j] * t * t;
  auto f = make_forecaster(cv_file(W, P), "cv");
  ASSERT_TRUE(f) << f.error();
  trajectory_forecasts r;
  ASSERT_FALSE(forecast_along(**f.value, x, 1, stride, 0, r));
  ASSERT_EQ(r.starts, (std::vector<std::size_t>{0, 2, 4, 6, 8, 10, 12}));  // s + W + P <= 20
  ASSERT_EQ(r.predictions.size(), 7u * P * 3);
  // Forecast i, step m (1-based) predicts sample starts[i] + W - 1 + m.
  const int t0 = 10 + W - 1;  // forecast 5
  for (int m = 1; m <= P; ++m)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(r.predictions[(5 * P + m - 1) * 3 + j], c[j] * (t0 + m) * (t0 + m) - c[j] * m * (m + 1), 1e-6);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.rmse[j], std::abs(c[j]) * std::sqrt((4.0 + 36.0 + 144.0) / 3.0), 1e-6 * std::abs(c[j]) + 1e-9);
    // Per forecast, Pearson of the line m -> a + b m and of (t0 + m)^2 over m = 1..3 is
    // (4 t0 + 8) / sqrt(2 ((2 t0 + 11/3)^2 + 4/9 + (2 t0 + 13/3)^2)) (the sign of c_j cancels).
    double mean = 0;
    for (std::size_t s : r.starts) {
      const double u = double(s) + W - 1;
      mean += (4 * u + 8) / std::sqrt(2 * ((2 * u + 11.0 / 3) * (2 * u + 11.0 / 3) + 4.0 / 9 +
                                           (2 * u + 13.0 / 3) * (2 * u + 13.0 / 3)));
    }
    EXPECT_NEAR(r.pcc[j], mean / 7.0, 2e-3) << "joint " << j;
    EXPECT_EQ(r.pcc_count[j], 7u);
  }
}

TEST(ForecastAlong, ExactOnALineAndAConstantChannelHasNoCorrelation) {
  const int W = 5, P = 4, T = 30;
  std::vector<double> x(T * 3);
  for (int t = 0; t < T; ++t) x[t * 3] = 0.5 + 0.01 * t, x[t * 3 + 1] = -0.2 - 0.003 * t, x[t * 3 + 2] = 1.25;
  auto f = make_forecaster(cv_file(W, P), "cv");
  ASSERT_TRUE(f) << f.error();
  trajectory_forecasts r;
  ASSERT_FALSE(forecast_along(**f.value, x, 0, 1, 2, r));
  EXPECT_EQ(r.steps, 2);
  EXPECT_EQ(r.starts.size(), std::size_t(T - W - 2 + 1));
  EXPECT_LT(r.rmse[0], 1e-6);
  EXPECT_LT(r.rmse[1], 1e-6);
  EXPECT_EQ(r.rmse[2], 0.0);
  EXPECT_NEAR(r.pcc[0], 1.0, 1e-4);
  EXPECT_NEAR(r.pcc[1], 1.0, 1e-4);
  EXPECT_EQ(r.pcc_count[2], 0u);  // a constant has no correlation: no forecast counts
  EXPECT_EQ(r.pcc[2], 0.0);
}

TEST(ForecastAlong, RefusesBadInput) {
  auto f = make_forecaster(cv_file(10, 5), "cv");
  ASSERT_TRUE(f) << f.error();
  trajectory_forecasts r;
  std::vector<double> short_traj(14 * 3, 0.0);
  auto e = forecast_along(**f.value, short_traj, 0, 1, 0, r);
  ASSERT_TRUE(e);
  EXPECT_EQ(*e, "the trajectory has 14 samples, fewer than W + P = 10 + 5 = 15");
  std::vector<double> x(20 * 3, 0.0);
  EXPECT_TRUE(forecast_along(**f.value, x, 0, 0, 0, r));   // stride 0
  EXPECT_TRUE(forecast_along(**f.value, x, 2, 1, 0, r));   // label 2 of 2
  EXPECT_TRUE(forecast_along(**f.value, x, 0, 1, 6, r));   // 6 > P steps
  x[7] = std::nan("");
  e = forecast_along(**f.value, x, 0, 1, 0, r);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("not finite"), std::string::npos);
  std::vector<double> ragged(20 * 3 + 1, 0.0);
  EXPECT_TRUE(forecast_along(**f.value, ragged, 0, 1, 0, r));
}

TEST(ClassifyAlong, CountsEverySlidingWindowAndThePrefix) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 10, 40);
  maherp::test::fill_random(m, 7);
  // The head ignores the pooled features: class 2 always wins.
  m.put("head.weight", {3, 8}, std::vector<float>(24, 0.0f));
  m.put("head.bias", {3}, {0.0f, 0.5f, 1.0f});
  auto c = make_classifier(m, "c");
  ASSERT_TRUE(c) << c.error();
  std::vector<double> x(57 * 3);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.1 * double(i));
  trajectory_classes r;
  ASSERT_FALSE(classify_along(**c.value, x, 0, r));
  EXPECT_EQ(r.vote, 2);
  EXPECT_EQ(r.prefix, 2);  // the prefix is cut to max_length = 40 samples
  EXPECT_EQ(r.votes, (std::vector<std::size_t>{0, 0, 57 - 10 + 1}));
  // Equal probabilities: the lowest index wins every window.
  m.put("head.bias", {3}, {0.25f, 0.25f, 0.25f});
  auto tie = make_classifier(m, "c");
  ASSERT_TRUE(tie) << tie.error();
  ASSERT_FALSE(classify_along(**tie.value, x, 5, r));
  EXPECT_EQ(r.votes, (std::vector<std::size_t>{57 - 5 + 1, 0, 0}));
  EXPECT_EQ(r.vote, 0);
  EXPECT_TRUE(classify_along(**c.value, x, 41, r));  // longer than max_length
  std::vector<double> short_traj(4 * 3, 0.0);
  EXPECT_TRUE(classify_along(**c.value, short_traj, 0, r));
}

}  // namespace
