// Test helpers: model files with seeded random weights, and a plain-loop double-precision
// Transformer (no cache, no Eigen) as an independent reference for the Eigen inference.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/predictors.hpp"

namespace maherp::test {

// The names joined as the messages list them ("a, b or c"): the reference the option tests
// hold every *_choices string to, as the messages list the names.
template <class names>
inline std::string choices_of(const names& n) {
  std::string s;
  for (std::size_t i = 0; i < n.size(); ++i)
    s += std::string(i == 0 ? "" : i + 1 == n.size() ? " or " : ", ") + std::string(n[i]);
  return s;
}

using runtime::model_file;

inline model_file transformer_meta(std::string_view arch, int labels, int d, int heads, int layers, int ffn,
                                   int window, int horizon_or_max_length) {
  model_file m;
  m.metadata["architecture"] = std::string(arch);
  std::vector<std::string> names;
  for (int i = 0; i < labels; ++i) names.push_back("label_" + std::to_string(i));
  m.metadata["labels"] = runtime::json_string_list(names);
  m.metadata["channels"] = runtime::json_string_list({"q1", "q2", "q3"});
  m.metadata["window"] = std::to_string(window);
  if (arch == runtime::transformer_classifier_name)
    m.metadata["max_length"] = std::to_string(horizon_or_max_length);
  else
    m.metadata["horizon"] = std::to_string(horizon_or_max_length);
  m.metadata["d_model"] = std::to_string(d);
  m.metadata["heads"] = std::to_string(heads);
  m.metadata["layers"] = std::to_string(layers);
  m.metadata["ffn"] = std::to_string(ffn);
  m.metadata["normalisation_mean"] = runtime::json_number_list({0.3, -0.2, 1.1});
  m.metadata["normalisation_std"] = runtime::json_number_list({0.5, 0.25, 0.8});
  m.metadata["normalisation_delta_std"] = runtime::json_number_list({0.01, 0.02, 0.005});
  return m;
}

// Fills every tensor the architecture needs with seeded uniform values in [-scale, scale];
// layer-norm weights around 1, covariances diagonal, priors uniform.
inline void fill_random(model_file& m, std::uint64_t seed, float scale = 0.3f) {
  auto want = runtime::expected_tensors(m, "test");
  if (!want) throw std::runtime_error(want.error());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  for (const auto& [name, shape] : *want.value) {
    std::size_t n = 1;
    for (auto d : shape) n *= std::size_t(d);
    std::vector<float> v(n);
    for (auto& x : v) x = u(rng);
    if (name.find("norm") != std::string::npos && name.ends_with(".weight"))
      for (auto& x : v) x = 1.0f + x;
    if (name == "residual_covariance") {
      const std::size_t C = std::size_t(shape[1]);
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = (i % (C * C)) % (C + 1) == 0 ? 1e-4f * float(1 + i % C) : 0.0f;
    }
    if (name == "prior")
      for (auto& x : v) x = 1.0f / float(n);
    m.put(name, shape, std::move(v));
  }
}

// The largest distance of a forecast `out` (steps x C) from constant-velocity extrapolation of
// the last two samples of `history` (samples x C): sample s of the forecast should be
// x_last + (s + 1) (x_last - x_before).
inline double constant_velocity_deviation(const std::vector<float>& history, const std::vector<float>& out, int C) {
  const std::size_t n = history.size() / std::size_t(C);
  double worst = 0;
  for (std::size_t s = 0; s < out.size() / std::size_t(C); ++s)
    for (std::size_t j = 0; j < std::size_t(C); ++j) {
      const double last = history[(n - 1) * C + j], v = last - history[(n - 2) * C + j];
      worst = std::max(worst, std::abs(out[s * C + j] - (last + v * double(s + 1))));
    }
  return worst;
}

// Reference Transformer in double with plain loops, straight from docs/models.md: pre-norm
// layers, no cache (every token recomputed), causal or not.
struct reference_transformer {
  const model_file& m;
  int d, heads, layers, ffn, C;
  std::vector<double> get(const std::string& n) const {
    const auto* t = m.find(n);
    return std::vector<double>(t->values.begin(), t->values.end());
  }
  static std::vector<double> linear(const std::vector<double>& x, const std::vector<double>& w, const std::vector<double>& b,
                                    int out, int in) {
    std::vector<double> y(out);
    for (int o = 0; o < out; ++o) {
      double s = b[o];
      for (int i = 0; i < in; ++i) s += w[std::size_t(o) * in + i] * x[i];
      y[o] = s;
    }
    return y;
  }
  static std::vector<double> norm(const std::vector<double>& x, const std::vector<double>& w, const std::vector<double>& b) {
    double mean = 0, var = 0;
    for (double v : x) mean += v;
    mean /= double(x.size());
    for (double v : x) var += (v - mean) * (v - mean);
    var /= double(x.size());
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) y[i] = (x[i] - mean) / std::sqrt(var + 1e-5) * w[i] + b[i];
    return y;
  }
  // tokens: n x 2C features; extra: per-token added vector (label embedding) or empty.
  std::vector<std::vector<double>> encode(const std::vector<std::vector<double>>& feats, const std::vector<double>& extra,
                                          bool causal) const {
    const int n = int(feats.size());
    auto win = get("input.weight"), bin = get("input.bias"), pos = get("position");
    std::vector<std::vector<double>> h(n);
    for (int t = 0; t < n; ++t) {
      h[t] = linear(feats[t], win, bin, d, 2 * C);
      for (int i = 0; i < d; ++i) h[t][i] += pos[std::size_t(t) * d + i] + (extra.empty() ? 0.0 : extra[i]);
    }
    const int hd = d / heads;
    for (int l = 0; l < layers; ++l) {
      std::string p = "layers." + std::to_string(l) + ".";
      auto n1w = get(p + "norm1.weight"), n1b = get(p + "norm1.bias"), qw = get(p + "attention.qkv.weight"),
           qb = get(p + "attention.qkv.bias"), ow = get(p + "attention.out.weight"), ob = get(p + "attention.out.bias"),
           n2w = get(p + "norm2.weight"), n2b = get(p + "norm2.bias"), f1w = get(p + "ffn.in.weight"),
           f1b = get(p + "ffn.in.bias"), f2w = get(p + "ffn.out.weight"), f2b = get(p + "ffn.out.bias");
      std::vector<std::vector<double>> qkv(n);
      for (int t = 0; t < n; ++t) qkv[t] = linear(norm(h[t], n1w, n1b), qw, qb, 3 * d, d);
      for (int t = 0; t < n; ++t) {
        std::vector<double> att(d, 0.0);
        for (int hh = 0; hh < heads; ++hh) {
          const int visible = causal ? t + 1 : n;
          std::vector<double> s(visible);
          double mx = -1e300;
          for (int u = 0; u < visible; ++u) {
            double dot = 0;
            for (int i = 0; i < hd; ++i) dot += qkv[t][hh * hd + i] * qkv[u][d + hh * hd + i];
            s[u] = dot / std::sqrt(double(hd));
            mx = std::max(mx, s[u]);
          }
          double z = 0;
          for (auto& v : s) z += (v = std::exp(v - mx));
          for (int u = 0; u < visible; ++u)
            for (int i = 0; i < hd; ++i) att[hh * hd + i] += s[u] / z * qkv[u][2 * d + hh * hd + i];
        }
        auto o = linear(att, ow, ob, d, d);
        for (int i = 0; i < d; ++i) h[t][i] += o[i];
      }
      for (int t = 0; t < n; ++t) {
        auto f = linear(norm(h[t], n2w, n2b), f1w, f1b, ffn, d);
        for (auto& v : f) v = std::max(v, 0.0);
        auto g = linear(f, f2w, f2b, d, ffn);
        for (int i = 0; i < d; ++i) h[t][i] += g[i];
      }
    }
    auto fw = get("final_norm.weight"), fb = get("final_norm.bias");
    for (auto& r : h) r = norm(r, fw, fb);
    return h;
  }
};

}  // namespace maherp::test
