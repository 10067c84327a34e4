// Evidence sources from forecasters (Gaussian one-step residuals) and classifiers (scaled
// likelihoods); buffers sized at construction, nothing allocated per sample.
#include "maherp/runtime/predictor_evidence.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace maherp::runtime {

namespace {

std::optional<std::string> check_bindings(const predictor_info& info, std::size_t table_labels,
                                          std::span<const evidence_binding> bindings) {
  for (const auto& b : bindings) {
    if (b.table_label < 0 || std::size_t(b.table_label) >= table_labels)
      return "binding to table label " + std::to_string(b.table_label) + ", which the tables do not have";
    if (b.model_label < 0 || std::size_t(b.model_label) >= info.labels.size())
      return "binding to model label " + std::to_string(b.model_label) + ", which the model does not have";
  }
  return std::nullopt;
}

}  // namespace

observation_ring::observation_ring(std::size_t channels, std::size_t capacity)
    : channels_(channels), capacity_(std::max<std::size_t>(capacity, 1)), data_(channels_ * capacity_, 0.0) {}

void observation_ring::push(std::span<const double> x) {
  const std::size_t slot = std::size_t(count_ % std::int64_t(capacity_));
  for (std::size_t j = 0; j < channels_; ++j) data_[slot * channels_ + j] = j < x.size() ? x[j] : 0.0;
  ++count_;
}

bool observation_ring::copy(std::int64_t first, std::size_t n, std::span<float> out) const {
  if (first < 0 || first + std::int64_t(n) > count_ || count_ - first > std::int64_t(capacity_)) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t slot = std::size_t((first + std::int64_t(i)) % std::int64_t(capacity_));
    for (std::size_t j = 0; j < channels_; ++j) out[i * channels_ + j] = float(data_[slot * channels_ + j]);
  }
  return true;
}

std::optional<std::string> dynamics_evidence::check(const forecaster& f, std::size_t table_labels,
                                                    std::span<const evidence_binding> bindings) {
  return check_bindings(f.info(), table_labels, bindings);
}

dynamics_evidence::dynamics_evidence(forecaster& f, std::size_t table_labels, std::vector<evidence_binding> bindings,
                                     double no_information)
    : f_(f), table_labels_(table_labels), bindings_(std::move(bindings)), no_information_(no_information),
      ring_(f.info().channels.size(), std::size_t(f.info().window) + 1) {
  if (auto e = check(f, table_labels, bindings_)) throw std::invalid_argument(*e);
  const std::size_t C = f.info().channels.size();
  history_.assign(std::size_t(f.info().window) * C, 0.0f);
  forecast_.assign(C, 0.0f);
  for (const auto& b : bindings_) {
    auto s = f.residual_covariance(b.model_label);
    Eigen::MatrixXd sigma = Eigen::Map<const Eigen::MatrixXf>(s.data(), Eigen::Index(C), Eigen::Index(C)).cast<double>();
    Eigen::LLT<Eigen::MatrixXd> llt(sigma);
    Eigen::MatrixXd L = llt.matrixL();
    Eigen::MatrixXd inv = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(Eigen::Index(C), Eigen::Index(C)));
    for (Eigen::Index r = 0; r < Eigen::Index(C); ++r)
      for (Eigen::Index c = 0; c < Eigen::Index(C); ++c) precision_chol_.push_back(inv(r, c));
    double log_det = 2 * L.diagonal().array().log().sum();
    log_norm_.push_back(-0.5 * (double(C) * std::log(2 * std::numbers::pi) + log_det));
  }
}

bool dynamics_evidence::evidence_at(std::int64_t t, std::span<double> out) {
  if (t < 0 || t >= ring_.count() || out.size() != table_labels_) return false;
  std::fill(out.begin(), out.end(), no_information_);
  const std::int64_t W = f_.info().window;
  if (t < W) return true;
  if (!ring_.copy(t - W, std::size_t(W), history_)) return false;
  const std::size_t C = f_.info().channels.size();
  float x[64];
  {
    std::span<float> xs(x, C);
    if (!ring_.copy(t, 1, xs)) return false;
  }
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const auto& b = bindings_[i];
    if (f_.forecast(history_, b.model_label, forecast_)) return false;
    // log N(x; mu, Sigma) = -1/2 |L^-1 (x - mu)|^2 - 1/2 log det(2 pi Sigma)
    double q = 0;
    const double* li = precision_chol_.data() + i * C * C;
    for (std::size_t r = 0; r < C; ++r) {
      double z = 0;
      for (std::size_t c = 0; c <= r; ++c) z += li[r * C + c] * (double(x[c]) - double(forecast_[c]));
      q += z * z;
    }
    out[std::size_t(b.table_label)] = -0.5 * q + log_norm_[i];
  }
  return true;
}

std::optional<std::string> classifier_evidence::check(const classifier& c, std::size_t table_labels,
                                                      std::span<const evidence_binding> bindings, int window) {
  if (window < 1 || window > c.info().max_length)
    return "window " + std::to_string(window) + " is outside the classifier's 1.." + std::to_string(c.info().max_length);
  return check_bindings(c.info(), table_labels, bindings);
}

classifier_evidence::classifier_evidence(classifier& c, std::size_t table_labels, std::vector<evidence_binding> bindings,
                                         int window, bool prefix)
    : c_(c), table_labels_(table_labels), bindings_(std::move(bindings)), window_(window), prefix_(prefix),
      ring_(c.info().channels.size(), std::size_t(prefix ? c.info().max_length : window)) {
  if (auto e = check(c, table_labels, bindings_, window)) throw std::invalid_argument(*e);
  input_.assign(std::size_t(prefix ? c.info().max_length : window) * c.info().channels.size(), 0.0f);
  probabilities_.assign(c.info().labels.size(), 0.0f);
}

bool classifier_evidence::evidence_at(std::int64_t t, std::span<double> out) {
  if (t < 0 || t >= ring_.count() || out.size() != table_labels_) return false;
  const std::int64_t longest = prefix_ ? c_.info().max_length : window_;
  const std::int64_t n = std::min<std::int64_t>(t + 1, longest);
  const std::size_t C = c_.info().channels.size();
  std::span<float> in(input_.data(), std::size_t(n) * C);
  if (!ring_.copy(t + 1 - n, std::size_t(n), in)) return false;
  if (c_.classify(in, probabilities_)) return false;
  std::fill(out.begin(), out.end(), 0.0);
  const auto prior = c_.prior();
  for (const auto& b : bindings_) {
    const double p = std::max(double(probabilities_[std::size_t(b.model_label)]), 1e-300);
    out[std::size_t(b.table_label)] = std::log(p) - std::log(double(prior[std::size_t(b.model_label)]));
  }
  return true;
}

}  // namespace maherp::runtime
