// Evidence sources for the filter from predictors: label-conditioned dynamics
// lambda_t(l) = log N(x_t; x̂_t|l, Sigma_l) and classifier scaled likelihoods p(l | window) / p(l).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "maherp/runtime/evidence_source.hpp"
#include "maherp/runtime/predictors.hpp"

namespace maherp::runtime {

// Which model label (forecaster label or classifier class) scores which table label.
struct evidence_binding {
  int table_label = 0;  // index into the tables' labels (level 0)
  int model_label = 0;  // index into the predictor's info().labels
};

// Observations pushed one sample at a time, the last `capacity` kept in a ring.
class observation_ring {
 public:
  observation_ring(std::size_t channels, std::size_t capacity);
  void push(std::span<const double> x);
  std::int64_t count() const { return count_; }
  // Copies samples [first, first + n) into out (n x C floats); false if not all are in the ring.
  bool copy(std::int64_t first, std::size_t n, std::span<float> out) const;

 private:
  std::size_t channels_, capacity_;
  std::vector<double> data_;
  std::int64_t count_ = 0;
};

// Dynamics evidence from one forecaster conditioned on several labels: for sample t >= W,
// lambda_t(l) = log N(x_t; x̂_t|l, Sigma_l) with x̂_t|l the one-step forecast from x_{t-W..t-1};
// for t < W, and for table labels without a binding, `no_information` (default 0).
class dynamics_evidence final : public evidence_source {
 public:
  // table_labels: tables.label_count(). Errors (bad bindings) are reported by `make`.
  static std::optional<std::string> check(const forecaster& f, std::size_t table_labels,
                                          std::span<const evidence_binding> bindings);
  dynamics_evidence(forecaster& f, std::size_t table_labels, std::vector<evidence_binding> bindings,
                    double no_information = 0.0);
  // Appends sample t = observed(): one value per channel.
  void observe(std::span<const double> x) { ring_.push(x); }
  std::int64_t observed() const { return ring_.count(); }
  // Valid for the last sample observed (and any t whose window is still in the ring).
  bool evidence_at(std::int64_t t, std::span<double> out) override;

 private:
  forecaster& f_;
  std::size_t table_labels_;
  std::vector<evidence_binding> bindings_;
  double no_information_;
  observation_ring ring_;
  std::vector<float> history_, forecast_;
  std::vector<double> precision_chol_;  // per binding: L^-1 of Sigma = L L^T, C x C
  std::vector<double> log_norm_;        // per binding: -1/2 log det(2 pi Sigma)
};

// Classifier evidence: log p(c | window) - log p(c) for the class c bound to each table label
// (0, a likelihood ratio of one, for unbound labels). The window is the last `window` samples
// (sliding), or with `prefix` every sample since the start, up to the model's max_length.
class classifier_evidence final : public evidence_source {
 public:
  static std::optional<std::string> check(const classifier& c, std::size_t table_labels,
                                          std::span<const evidence_binding> bindings, int window);
  classifier_evidence(classifier& c, std::size_t table_labels, std::vector<evidence_binding> bindings,
                      int window, bool prefix);
  void observe(std::span<const double> x) { ring_.push(x); }
  std::int64_t observed() const { return ring_.count(); }
  bool evidence_at(std::int64_t t, std::span<double> out) override;

 private:
  classifier& c_;
  std::size_t table_labels_;
  std::vector<evidence_binding> bindings_;
  int window_;
  bool prefix_;
  observation_ring ring_;
  std::vector<float> input_, probabilities_;
};

}  // namespace maherp::runtime
