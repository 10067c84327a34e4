// The libtorch side of training, behind plain types, so that only torch_backend.cpp includes libtorch.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "maherp/runtime/model_file.hpp"
#include "maherp/training/training.hpp"

namespace maherp::training::detail {

// Sequences of W + P samples (forecaster) with their label index.
struct sequence_set {
  int length = 0, channels = 0;
  std::vector<float> x;    // count x length x channels
  std::vector<int> label;  // count
  std::size_t count() const { return label.size(); }
};

// Whole trajectories (classifier) with their class index.
struct trajectory_set {
  int samples = 0, channels = 0;
  std::vector<float> x;    // count x samples x channels
  std::vector<int> label;  // count
  std::size_t count() const { return label.size(); }
};

// Called after every batch (epoch, batch, batches, running loss) and epoch.
struct progress_hooks {
  std::function<void(int epoch, std::size_t batch, std::size_t batches, double loss)> batch;
  std::function<void(const epoch_record&)> epoch;
};

// The per-(label, channel) factors the forecaster loss multiplies its normalised residuals by,
// row-major [L, C]: delta_std_j / s_{l,j} from the metadata's loss_delta_scale (its square root
// when loss_weighting is sqrt_per_label); nullopt if that is missing, of the wrong size or not
// positive.
std::optional<std::vector<float>> loss_weights(const runtime::model_file& m);

// Fills m's tensors (named and shaped by runtime::expected_tensors) by Adam on the training set
// with early stopping on the validation set; returns nullopt or why it stopped without a model.
// With `init` (checked by the caller to have m's architecture), training starts from its weights,
// which are the epoch-0 candidate of the early stopping.
std::optional<std::string> fit_forecaster(runtime::model_file& m, const sequence_set& train, const sequence_set& validation,
                                          const train_options& o, train_report& report, const progress_hooks& hooks,
                                          const volatile bool* interrupted, const runtime::model_file* init = nullptr);
std::optional<std::string> fit_classifier(runtime::model_file& m, const trajectory_set& train,
                                          const trajectory_set& validation, const train_options& o,
                                          train_report& report, const progress_hooks& hooks,
                                          const volatile bool* interrupted);

}  // namespace maherp::training::detail
