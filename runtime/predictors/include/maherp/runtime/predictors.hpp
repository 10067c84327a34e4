// Neural and baseline predictors (forecasters, classifiers) run with Eigen on one thread: a
// registry of architectures keyed by name, loaded from model files (docs/models.md); inference
// allocates nothing after loading.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/option_names.hpp"

namespace maherp::runtime {

enum class model_kind { forecaster, classifier };

// What every predictor file says about itself (metadata, validated at load).
struct predictor_info {
  std::string architecture;
  model_kind kind = model_kind::forecaster;
  std::vector<std::string> labels;    // forecaster: conditioning labels; classifier: classes
  std::vector<std::string> channels;  // observation channels, e.g. q1, q2, q3
  int window = 0;   // forecaster: W, the history it reads; classifier: the trained window length
  int horizon = 0;  // forecaster: P, the most steps one forecast gives; classifier: 0
  int max_length = 0;  // classifier: the longest input (prefix) it accepts; forecaster: W
  int label_index(std::string_view label) const;  // -1 if unknown
};

// x̂_{t+1..t+k} | label from the last W samples.
class forecaster {
 public:
  virtual ~forecaster() = default;
  const predictor_info& info() const { return info_; }
  // history: the last W samples, W x C row-major (C = channels); out: k x C row-major for
  // 1 <= k <= P steps. Returns a sentence when a size or the label is wrong (out untouched), else
  // nullopt. Allocation-free.
  virtual std::optional<std::string> forecast(std::span<const float> history, int label,
                                              std::span<float> out) = 0;
  // Sigma_l, the covariance (C x C row-major) of the one-step forecast residuals on training data.
  std::span<const float> residual_covariance(int label) const;

 protected:
  predictor_info info_;
  std::vector<float> residual_covariance_;  // L x C x C
};

// p(class | window) for a window or prefix of 1..max_length samples.
class classifier {
 public:
  virtual ~classifier() = default;
  const predictor_info& info() const { return info_; }
  // window: n x C row-major, 1 <= n <= max_length; probabilities: one per class (they sum to 1).
  // Returns a sentence when a size is wrong, else nullopt. Allocation-free.
  virtual std::optional<std::string> classify(std::span<const float> window,
                                              std::span<float> probabilities) = 0;
  // p(class) in the training data, for scaled likelihoods p(l | window) / p(l).
  std::span<const float> prior() const { return prior_; }

 protected:
  predictor_info info_;
  std::vector<float> prior_;
};

// One registered architecture: its name, kind and what it needs.
struct architecture_info {
  std::string_view name;
  model_kind kind;
  std::string_view summary;  // one sentence for docs and messages
};
// Every registered architecture, in registration order.
std::span<const architecture_info> architectures();
const architecture_info* find_architecture(std::string_view name);

// The tensors (name and shape) the file's architecture and metadata require, in canonical order,
// or an error naming the metadata key that is missing or invalid.
result<std::vector<std::pair<std::string, std::vector<std::int64_t>>>> expected_tensors(
    const model_file& m, std::string_view source);

// Builds a predictor from a decoded model file: checks the metadata, every tensor's presence and
// shape against the architecture, extra tensors, and value constraints (covariances positive
// definite, priors a distribution). `source` names the file in messages.
result<std::unique_ptr<forecaster>> make_forecaster(model_file m, std::string_view source);
result<std::unique_ptr<classifier>> make_classifier(model_file m, std::string_view source);
// Reads, decodes and builds in one go.
result<std::unique_ptr<forecaster>> load_forecaster(const std::filesystem::path& path);
result<std::unique_ptr<classifier>> load_classifier(const std::filesystem::path& path);

// Architecture names.
inline constexpr std::string_view transformer_forecaster_name = "transformer_forecaster";
inline constexpr std::string_view transformer_classifier_name = "transformer_classifier";
inline constexpr std::string_view constant_velocity_name = "constant_velocity";
inline constexpr std::string_view dct_ridge_name = "dct_ridge";

// What a transformer_forecaster's output head predicts (metadata "target"): the normalised
// one-step difference, or its change from the last token's difference (docs/models.md).
enum class forecast_target { difference, second_difference };
// The metadata values, and the spellings of `maherp train --target`.
inline constexpr std::array<std::string_view, 2> forecast_target_names{"difference",
                                                                       "second_difference"};
inline constexpr std::array<std::string_view, 2> forecast_target_option_names{"difference",
                                                                              "second-difference"};
inline constexpr std::string_view forecast_target_choices = "difference or second_difference";
inline constexpr std::string_view forecast_target_option_choices =
    "difference or second-difference";
// A metadata value (never the command line's spelling); empty for any other name.
inline std::optional<forecast_target> parse_forecast_target(std::string_view name) {
  return parse_option_name<forecast_target>(forecast_target_names, name);
}
inline std::string_view forecast_target_name(forecast_target t) {
  return option_name(forecast_target_names, t);
}
// A value of --target; empty for any other name.
inline std::optional<forecast_target> parse_forecast_target_option(std::string_view name) {
  return parse_option_name<forecast_target>(forecast_target_option_names, name);
}
inline std::string_view forecast_target_option_name(forecast_target t) {
  return option_name(forecast_target_option_names, t);
}

// The scale a transformer_forecaster measures one-step differences in (metadata
// "delta_scaling"): delta_std per channel, or each label's own scale per channel (docs/models.md).
enum class delta_scaling { global, per_label };
inline constexpr std::array<std::string_view, 2> delta_scaling_names{"global", "per_label"};
inline constexpr std::array<std::string_view, 2> delta_scaling_option_names{"global", "per-label"};
inline constexpr std::string_view delta_scaling_choices = "global or per_label";
inline constexpr std::string_view delta_scaling_option_choices = "global or per-label";
inline std::optional<delta_scaling> parse_delta_scaling(std::string_view name) {
  return parse_option_name<delta_scaling>(delta_scaling_names, name);
}
inline std::string_view delta_scaling_name(delta_scaling s) {
  return option_name(delta_scaling_names, s);
}
// A value of --delta-scaling; empty for any other name.
inline std::optional<delta_scaling> parse_delta_scaling_option(std::string_view name) {
  return parse_option_name<delta_scaling>(delta_scaling_option_names, name);
}
inline std::string_view delta_scaling_option_name(delta_scaling s) {
  return option_name(delta_scaling_option_names, s);
}

// The target of a model file: difference when the key is absent, nullopt when its value is not
// one of forecast_target_names.
std::optional<forecast_target> forecaster_target(const model_file& m);
// The difference scaling of a model file: global when the key is absent, nullopt when its value
// is not one of delta_scaling_names.
std::optional<delta_scaling> forecaster_delta_scaling(const model_file& m);

// The orthonormal DCT-II basis used by dct_ridge: row k, column t is
// s_k cos(pi (t + 1/2) k / W), s_0 = sqrt(1/W), s_k = sqrt(2/W). K x W row-major.
std::vector<double> dct_basis(int basis, int window);

// Closed-form ridge regression for dct_ridge, accumulated window by window (normal equations per
// label in double): features phi = [DCT of (x_t - x_{W-1}) per channel, 1], targets
// x_{W-1+k} - x_{W-1} for k = 1..P; W_l = (Phi^T Phi + lambda I')^-1 Phi^T Y, I' leaving the bias
// unpenalised.
class dct_ridge_fit {
 public:
  dct_ridge_fit(int labels, int channels, int window, int horizon, int basis);
  // history: W x C, future: P x C (row-major).
  void add(int label, std::span<const double> history, std::span<const double> future);
  // The "weights" tensor [L, K*C + 1, P*C]; a label without data gets zero weights.
  std::vector<float> solve(double lambda) const;
  std::size_t count(int label) const { return counts_[label]; }

 private:
  int labels_, channels_, window_, horizon_, basis_;
  std::vector<double> basis_matrix_;
  std::vector<double> gram_, cross_;  // per label: F x F and F x (P*C)
  std::vector<std::size_t> counts_;
};

}  // namespace maherp::runtime
