// Descriptive statistics (statistics.hpp). The order of every sum is part of the contract: the
// reports print these numbers to the last digit, so a rewrite must add in the same order.
#include "maherp/runtime/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace maherp::runtime {

std::optional<double> mean(std::span<const double> v) {
  if (v.empty()) return std::nullopt;
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

std::optional<mean_sd> mean_and_population_sd(std::span<const double> v) {
  if (v.empty()) return std::nullopt;
  mean_sd r;
  r.count = v.size();
  r.mean = *mean(v);
  double s = 0;
  for (double x : v) s += (x - r.mean) * (x - r.mean);
  r.sd = std::sqrt(s / double(v.size()));
  return r;
}

std::optional<double> rmse(std::span<const double> predicted, std::span<const double> truth) {
  pooled_rmse r;
  const std::size_t n = std::min(predicted.size(), truth.size());
  for (std::size_t i = 0; i < n; ++i) r.add(predicted[i], truth[i]);
  return r.value();
}

std::optional<double> pooled_rmse::value() const {
  if (count_ == 0) return std::nullopt;
  return std::sqrt(squared_error_ / double(count_));
}

std::optional<double> pearson_correlation(std::span<const double> x, std::span<const double> y,
                                          double min_sd) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= double(n), my /= double(n);
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0) || !(syy > 0)) return std::nullopt;
  const double sdx = std::sqrt(sxx / double(n)), sdy = std::sqrt(syy / double(n));
  if (!(sdx >= min_sd) || !(sdy >= min_sd)) return std::nullopt;
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

std::optional<proportion_interval> wilson_interval(std::size_t successes, std::size_t n, double z) {
  if (n == 0) return std::nullopt;
  const double nn = double(n), p = double(successes) / nn;
  const double centre = p + z * z / (2 * nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn));
  const double d = 1 + z * z / nn;
  return proportion_interval{std::max(0.0, (centre - half) / d),
                             std::min(1.0, (centre + half) / d)};
}

}  // namespace maherp::runtime
