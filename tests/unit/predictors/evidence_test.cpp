// Evidence sources against closed forms: Gaussian log densities of known residuals, and scaled
// likelihoods of a classifier whose output does not depend on its input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "helpers.hpp"
#include "maherp/runtime/predictor_evidence.hpp"

namespace {

using namespace maherp::runtime;

TEST(DynamicsEvidence, GaussianLogDensityOfTheOneStepResidual) {
  model_file m;
  m.metadata["architecture"] = "constant_velocity";
  m.metadata["labels"] = json_string_list({"a", "b"});
  m.metadata["channels"] = json_string_list({"q1", "q2"});
  m.metadata["window"] = "3";
  m.metadata["horizon"] = "1";
  // Sigma_a = diag(0.01, 0.04); Sigma_b = [[0.02, 0.01], [0.01, 0.03]]
  m.put("residual_covariance", {2, 2, 2}, {0.01f, 0, 0, 0.04f, 0.02f, 0.01f, 0.01f, 0.03f});
  auto f = make_forecaster(m, "cv");
  ASSERT_TRUE(f) << f.error();
  // Table labels: 0 <- b, 1 unbound, 2 <- a.
  dynamics_evidence ev(**f.value, 3, {{0, 1}, {2, 0}}, -7.0);
  std::vector<double> out(3);
  // On a line x = (0.1 t, -0.2 t) and then a jump of r = (0.05, -0.1) at t = 3.
  for (int t = 0; t < 3; ++t) {
    ev.observe(std::vector<double>{0.1 * t, -0.2 * t});
    ASSERT_TRUE(ev.evidence_at(t, out));
    for (double v : out) EXPECT_EQ(v, -7.0);  // no window yet: no information
  }
  const double r0 = 0.05, r1 = -0.1;
  ev.observe(std::vector<double>{0.3 + r0, -0.6 + r1});
  ASSERT_TRUE(ev.evidence_at(3, out));
  const double log2pi = std::log(2 * std::numbers::pi);
  const double la = -0.5 * (r0 * r0 / 0.01 + r1 * r1 / 0.04) - 0.5 * (2 * log2pi + std::log(0.01 * 0.04));
  const double det = 0.02 * 0.03 - 0.01 * 0.01;
  const double qb = (0.03 * r0 * r0 - 2 * 0.01 * r0 * r1 + 0.02 * r1 * r1) / det;
  const double lb = -0.5 * qb - 0.5 * (2 * log2pi + std::log(det));
  EXPECT_NEAR(out[2], la, 1e-4);
  EXPECT_NEAR(out[0], lb, 1e-4);
  EXPECT_EQ(out[1], -7.0);
  // No sample 4 yet; a wrong output size is refused.
  EXPECT_FALSE(ev.evidence_at(4, out));
  std::vector<double> small(2);
  EXPECT_FALSE(ev.evidence_at(3, small));
}

TEST(DynamicsEvidence, RefusesBindingsOutsideTheModelOrTables) {
  model_file m;
  m.metadata["architecture"] = "constant_velocity";
  m.metadata["labels"] = json_string_list({"a"});
  m.metadata["channels"] = json_string_list({"q1"});
  m.metadata["window"] = "2";
  m.metadata["horizon"] = "1";
  m.put("residual_covariance", {1, 1, 1}, {1.0f});
  auto f = make_forecaster(m, "cv");
  ASSERT_TRUE(f) << f.error();
  std::vector<evidence_binding> bad_model{{0, 1}}, bad_table{{5, 0}};
  EXPECT_TRUE(dynamics_evidence::check(**f.value, 2, bad_model));
  EXPECT_TRUE(dynamics_evidence::check(**f.value, 2, bad_table));
  std::vector<evidence_binding> good{{1, 0}};
  EXPECT_FALSE(dynamics_evidence::check(**f.value, 2, good));
}

TEST(ClassifierEvidence, ScaledLikelihoodOfAConstantClassifier) {
  // All weights zero but the head's bias: p(c | window) = softmax(bias) for every window.
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 12);
  maherp::test::fill_random(m, 9);
  for (auto& t : m.tensors)
    if (t.name != "prior") std::fill(t.values.begin(), t.values.end(), 0.0f);
  m.find("head.bias")->values = {0.5f, -1.0f, 2.0f};
  m.find("prior")->values = {0.5f, 0.3f, 0.2f};
  auto c = make_classifier(m, "c");
  ASSERT_TRUE(c) << c.error();
  const double z = std::exp(0.5) + std::exp(-1.0) + std::exp(2.0);
  const double p[3] = {std::exp(0.5) / z, std::exp(-1.0) / z, std::exp(2.0) / z}, prior[3] = {0.5, 0.3, 0.2};
  for (bool prefix : {false, true}) {
    // Table labels 0..3: 0 <- class 2, 1 <- class 0, 2 unbound, 3 <- class 0.
    classifier_evidence ev(**c.value, 4, {{0, 2}, {1, 0}, {3, 0}}, 4, prefix);
    std::vector<double> out(4);
    for (int t = 0; t < 15; ++t) {
      ev.observe(std::vector<double>{0.1 * t, 0.2, -0.3 * t});
      ASSERT_TRUE(ev.evidence_at(t, out));
      EXPECT_NEAR(out[0], std::log(p[2] / prior[2]), 1e-5);
      EXPECT_NEAR(out[1], std::log(p[0] / prior[0]), 1e-5);
      EXPECT_EQ(out[2], 0.0);
      EXPECT_NEAR(out[3], std::log(p[0] / prior[0]), 1e-5);
    }
  }
  std::vector<evidence_binding> none;
  EXPECT_TRUE(classifier_evidence::check(**c.value, 4, none, 13));  // longer than max_length 12
}

}  // namespace
