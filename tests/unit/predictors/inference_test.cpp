// Eigen inference against independent references: a plain-loop double Transformer without a
// cache, and closed forms for the baselines (constant velocity on a line, ridge on a polynomial).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "helpers.hpp"
#include "maherp/runtime/predictors.hpp"

namespace {

using namespace maherp::runtime;
using maherp::test::reference_transformer;

std::vector<float> wavy_history(int W, int C, double phase) {
  std::vector<float> h(std::size_t(W) * C);
  for (int t = 0; t < W; ++t)
    for (int j = 0; j < C; ++j) h[std::size_t(t) * C + j] = float(0.3 * std::sin(0.05 * t + phase + j) + 0.1 * j);
  return h;
}

// The forecaster's formula (docs/models.md) with the reference encoder, every step recomputing
// every token. With target second_difference the head's output is added to the last token's
// normalised difference.
// `label_delta` (L x C), where given, replaces delta_std by the label's own scales.
std::vector<double> reference_forecast(const model_file& m, const std::vector<float>& history, int label, int steps,
                                       bool second_difference = false, const std::vector<double>& label_delta = {}) {
  const int C = 3, d = 8;
  reference_transformer ref{m, d, 2, 2, 16, C};
  const double mean[3] = {0.3, -0.2, 1.1}, sd[3] = {0.5, 0.25, 0.8};
  double dsd[3] = {0.01, 0.02, 0.005};
  if (!label_delta.empty())
    for (int j = 0; j < C; ++j) dsd[j] = label_delta[std::size_t(label * C + j)];
  const int W = int(history.size()) / C;
  std::vector<std::vector<double>> feats;
  std::vector<double> x(C), prev(C);
  for (int t = 0; t < W; ++t) {
    std::vector<double> f(2 * C);
    for (int j = 0; j < C; ++j) {
      double v = history[std::size_t(t) * C + j];
      f[j] = (v - mean[j]) / sd[j];
      f[C + j] = t == 0 ? 0.0 : (v - history[std::size_t(t - 1) * C + j]) / dsd[j];
      x[j] = v;
    }
    feats.push_back(f);
  }
  auto emb_all = ref.get("label_embedding");
  std::vector<double> emb(emb_all.begin() + label * d, emb_all.begin() + (label + 1) * d);
  auto ow = ref.get("output.weight"), ob = ref.get("output.bias");
  std::vector<double> out;
  for (int s = 0; s < steps; ++s) {
    auto h = ref.encode(feats, emb, true);
    auto y = reference_transformer::linear(h.back(), ow, ob, C, d);
    if (second_difference)
      for (int j = 0; j < C; ++j) y[j] += feats.back()[std::size_t(C + j)];
    std::vector<double> f(2 * C);
    for (int j = 0; j < C; ++j) {
      x[j] += y[j] * dsd[j];
      out.push_back(x[j]);
      f[j] = (x[j] - mean[j]) / sd[j];
      f[C + j] = y[j];
    }
    feats.push_back(f);
  }
  return out;
}

TEST(TransformerForecaster, MatchesThePlainReferenceWithoutCache) {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 3, 8, 2, 2, 16, 12, 6);
  maherp::test::fill_random(m, 11);
  auto f = make_forecaster(m, "f");
  ASSERT_TRUE(f) << f.error();
  for (int label = 0; label < 3; ++label) {
    auto h = wavy_history(12, 3, 0.7 * label);
    std::vector<float> out(6 * 3);
    ASSERT_FALSE((*f.value)->forecast(h, label, out));
    auto ref = reference_forecast(m, h, label, 6);
    for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], ref[i], 2e-5) << "label " << label << " i " << i;
    // Fewer steps give the same first steps (the cache is rebuilt per call).
    std::vector<float> two(2 * 3);
    ASSERT_FALSE((*f.value)->forecast(h, label, two));
    for (std::size_t i = 0; i < two.size(); ++i) EXPECT_EQ(two[i], out[i]);
  }
  // The label changes the forecast.
  auto h = wavy_history(12, 3, 0.0);
  std::vector<float> a(18), b(18);
  ASSERT_FALSE((*f.value)->forecast(h, 0, a));
  ASSERT_FALSE((*f.value)->forecast(h, 1, b));
  EXPECT_NE(a, b);
}

TEST(TransformerForecaster, SecondDifferenceTargetMatchesThePlainReference) {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 3, 8, 2, 2, 16, 12, 6);
  maherp::test::fill_random(m, 12);
  m.metadata["target"] = "second_difference";
  auto f = make_forecaster(m, "f");
  ASSERT_TRUE(f) << f.error();
  auto plain = m;
  plain.metadata["target"] = "difference";
  auto g = make_forecaster(plain, "g");
  ASSERT_TRUE(g) << g.error();
  for (int label = 0; label < 3; ++label) {
    auto h = wavy_history(12, 3, 0.7 * label);
    std::vector<float> out(6 * 3), other(6 * 3);
    ASSERT_FALSE((*f.value)->forecast(h, label, out));
    ASSERT_FALSE((*g.value)->forecast(h, label, other));
    auto ref = reference_forecast(m, h, label, 6, true);
    for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], ref[i], 2e-5) << "label " << label << " i " << i;
    EXPECT_NE(out, other);  // the target changes what the same weights forecast
  }
}

// delta_scaling per_label: each label's differences in its own scales (the reference divides and
// multiplies by them); with every label's scales equal to delta_std, the same bits as global.
TEST(TransformerForecaster, PerLabelDifferenceScalesMatchThePlainReference) {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 3, 8, 2, 2, 16, 12, 6);
  maherp::test::fill_random(m, 14);
  const std::vector<double> scales = {0.002, 0.02, 0.001, 0.01, 0.004, 0.005, 0.0005, 0.01, 0.005};
  auto scaled = m;
  scaled.metadata["delta_scaling"] = "per_label";
  scaled.metadata["normalisation_label_delta_std"] = json_number_list(scales);
  auto f = make_forecaster(scaled, "f");
  ASSERT_TRUE(f) << f.error();
  auto same = m;
  same.metadata["delta_scaling"] = "per_label";
  same.metadata["normalisation_label_delta_std"] = json_number_list({0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005});
  auto g = make_forecaster(same, "g");
  auto plain = make_forecaster(m, "p");
  ASSERT_TRUE(g && plain);
  for (int label = 0; label < 3; ++label) {
    auto h = wavy_history(12, 3, 0.5 * label);
    std::vector<float> out(6 * 3), a(6 * 3), b(6 * 3);
    ASSERT_FALSE((*f.value)->forecast(h, label, out));
    auto ref = reference_forecast(m, h, label, 6, false, scales);
    for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], ref[i], 2e-5) << "label " << label << " i " << i;
    ASSERT_FALSE((*g.value)->forecast(h, label, a));
    ASSERT_FALSE((*plain.value)->forecast(h, label, b));
    EXPECT_EQ(a, b) << "label " << label;
  }
}

// With a zero output head, target second_difference keeps the last difference: the forecast is
// constant-velocity extrapolation from the last two samples of any history.
TEST(TransformerForecaster, SecondDifferenceWithAZeroHeadExtrapolatesAtConstantVelocity) {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 2, 8, 2, 2, 16, 12, 6);
  maherp::test::fill_random(m, 13);
  m.metadata["target"] = "second_difference";
  for (auto& t : m.tensors)
    if (t.name == "output.weight" || t.name == "output.bias") std::fill(t.values.begin(), t.values.end(), 0.0f);
  auto f = make_forecaster(m, "f");
  ASSERT_TRUE(f) << f.error();
  auto h = wavy_history(12, 3, 0.4);
  std::vector<float> out(6 * 3);
  ASSERT_FALSE((*f.value)->forecast(h, 1, out));
  EXPECT_LE(maherp::test::constant_velocity_deviation(h, out, 3), 1e-6);
}

TEST(TransformerForecaster, RejectsShortWindowsWrongLabelsAndHorizons) {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 2, 8, 2, 2, 16, 12, 6);
  maherp::test::fill_random(m, 3);
  auto f = make_forecaster(m, "f");
  ASSERT_TRUE(f);
  std::vector<float> out(3 * 3);
  auto short_history = wavy_history(11, 3, 0);
  auto e = (*f.value)->forecast(short_history, 0, out);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("holds 11 samples but the forecaster needs a window of W = 12"), std::string::npos) << *e;
  auto h = wavy_history(12, 3, 0);
  EXPECT_TRUE((*f.value)->forecast(h, 2, out));
  std::vector<float> too_long(7 * 3);
  EXPECT_TRUE((*f.value)->forecast(h, 0, too_long));
}

TEST(TransformerClassifier, MatchesThePlainReferenceForWindowsAndPrefixes) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 2, 16, 4, 20);
  maherp::test::fill_random(m, 5, 0.5f);
  auto c = make_classifier(m, "c");
  ASSERT_TRUE(c) << c.error();
  reference_transformer ref{m, 8, 2, 2, 16, 3};
  const double mean[3] = {0.3, -0.2, 1.1}, sd[3] = {0.5, 0.25, 0.8}, dsd[3] = {0.01, 0.02, 0.005};
  for (int n : {1, 4, 13, 20}) {
    auto w = wavy_history(n, 3, 0.2 * n);
    std::vector<std::vector<double>> feats;
    for (int t = 0; t < n; ++t) {
      std::vector<double> f(6);
      for (int j = 0; j < 3; ++j) {
        f[j] = (w[t * 3 + j] - mean[j]) / sd[j];
        f[3 + j] = t == 0 ? 0.0 : (double(w[t * 3 + j]) - w[(t - 1) * 3 + j]) / dsd[j];
      }
      feats.push_back(f);
    }
    auto h = ref.encode(feats, {}, false);
    std::vector<double> pooled(8, 0.0);
    for (auto& r : h)
      for (int i = 0; i < 8; ++i) pooled[i] += r[i] / n;
    auto logits = reference_transformer::linear(pooled, ref.get("head.weight"), ref.get("head.bias"), 3, 8);
    double mx = std::max({logits[0], logits[1], logits[2]}), z = 0;
    for (auto& v : logits) z += (v = std::exp(v - mx));
    std::vector<float> p(3);
    ASSERT_FALSE((*c.value)->classify(w, p));
    for (int l = 0; l < 3; ++l) EXPECT_NEAR(p[l], logits[l] / z, 1e-5) << "n " << n;
  }
  std::vector<float> p(3);
  auto too_long = wavy_history(21, 3, 0);
  auto e = (*c.value)->classify(too_long, p);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("1 to 20 samples"), std::string::npos);
}

model_file baseline_file(std::string_view arch, int W, int P, int basis = 0) {
  model_file m;
  m.metadata["architecture"] = std::string(arch);
  m.metadata["labels"] = json_string_list({"up", "down"});
  m.metadata["channels"] = json_string_list({"q1", "q2", "q3"});
  m.metadata["window"] = std::to_string(W);
  m.metadata["horizon"] = std::to_string(P);
  if (basis) m.metadata["basis"] = std::to_string(basis);
  std::vector<float> cov(2 * 9, 0.0f);
  for (int l = 0; l < 2; ++l)
    for (int j = 0; j < 3; ++j) cov[l * 9 + j * 4] = 1e-4f;
  m.put("residual_covariance", {2, 3, 3}, cov);
  return m;
}

TEST(ConstantVelocity, IsExactOnALine) {
  auto f = make_forecaster(baseline_file(constant_velocity_name, 10, 5), "cv");
  ASSERT_TRUE(f) << f.error();
  // x_j(t) = a_j + b_j t
  const float a[3] = {0.5f, -1.0f, 0.25f}, b[3] = {0.01f, -0.02f, 0.005f};
  std::vector<float> h(30);
  for (int t = 0; t < 10; ++t)
    for (int j = 0; j < 3; ++j) h[t * 3 + j] = a[j] + b[j] * float(t);
  std::vector<float> out(15);
  ASSERT_FALSE((*f.value)->forecast(h, 1, out));
  for (int s = 0; s < 5; ++s)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(out[s * 3 + j], a[j] + b[j] * float(10 + s), 1e-6);
}

TEST(DctRidge, BasisIsOrthonormal) {
  const int W = 16;
  auto b = dct_basis(W, W);
  for (int k = 0; k < W; ++k)
    for (int l = 0; l < W; ++l) {
      double s = 0;
      for (int t = 0; t < W; ++t) s += b[k * W + t] * b[l * W + t];
      EXPECT_NEAR(s, k == l ? 1.0 : 0.0, 1e-12);
    }
}

TEST(DctRidge, IsExactOnQuadratics) {
  // Windows of random quadratics x(t) = a + b t + c t^2: the future is a linear function of the
  // window, so ridge with a vanishing penalty fits it exactly; a new quadratic is then extrapolated
  // exactly (to float rounding).
  const int W = 20, P = 8, K = 4, C = 3;
  dct_ridge_fit fit(2, C, W, P, K);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  auto quad = [&](double a, double b, double c, int t) { return a + b * t / W + c * double(t) * t / (W * W); };
  for (int n = 0; n < 200; ++n) {
    std::vector<double> h(W * C), fut(P * C);
    double co[3][3];
    for (auto& r : co)
      for (auto& v : r) v = u(rng);
    for (int t = 0; t < W + P; ++t)
      for (int j = 0; j < C; ++j) (t < W ? h[t * C + j] : fut[(t - W) * C + j]) = quad(co[j][0], co[j][1], co[j][2], t);
    fit.add(n % 2, h, fut);
  }
  auto m = baseline_file(dct_ridge_name, W, P, K);
  m.put("weights", {2, K * C + 1, P * C}, fit.solve(1e-10));
  auto f = make_forecaster(m, "ridge");
  ASSERT_TRUE(f) << f.error();
  std::vector<float> h(W * C), out(P * C);
  const double co[3][3] = {{0.2, -0.4, 0.7}, {-0.5, 0.1, 0.3}, {0.9, 0.6, -0.8}};
  for (int t = 0; t < W; ++t)
    for (int j = 0; j < C; ++j) h[t * C + j] = float(quad(co[j][0], co[j][1], co[j][2], t));
  for (int label = 0; label < 2; ++label) {
    ASSERT_FALSE((*f.value)->forecast(h, label, out));
    for (int s = 0; s < P; ++s)
      for (int j = 0; j < C; ++j) EXPECT_NEAR(out[s * C + j], quad(co[j][0], co[j][1], co[j][2], W + s), 2e-4);
  }
}

TEST(DctRidge, LabelWithoutDataGetsZeroWeightsAndHoldsTheLastSample) {
  const int W = 6, P = 2, K = 2, C = 3;
  dct_ridge_fit fit(2, C, W, P, K);
  std::vector<double> h(W * C, 1.0), fut(P * C, 2.0);
  fit.add(0, h, fut);
  EXPECT_EQ(fit.count(1), 0u);
  auto w = fit.solve(1e-3);
  const std::size_t per_label = std::size_t(K * C + 1) * P * C;
  for (std::size_t i = per_label; i < 2 * per_label; ++i) EXPECT_EQ(w[i], 0.0f);
}

}  // namespace
