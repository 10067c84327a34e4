// Training of predictors (libtorch for the Transformers, closed form for the baselines) on the
// simulator's data sets, and libtorch reference inference on model files (parity, benchmarks).
// No libtorch type appears here: only training/src/torch_*.cpp include libtorch.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "maherp/runtime/dataset.hpp"
#include "maherp/runtime/model_file.hpp"
#include "maherp/training/options.hpp"

namespace maherp::training {

struct transformer_size {
  int d_model = 32, heads = 4, layers = 2, ffn = 64;
};

struct train_options {
  predictor_kind kind = predictor_kind::forecaster;
  std::filesystem::path data;
  std::string dataset = "D-0";
  std::vector<std::string> labels;   // data-set labels used (all when empty)
  std::vector<std::string> classes;  // classifier: class name per label (the labels when empty)
  std::filesystem::path output;
  training::baseline baseline = training::baseline::dct_ridge;  // what `train baseline` fits
  int basis = 8;                       // dct_ridge: DCT coefficients per channel
  double ridge = 1e-6;                 // dct_ridge: penalty lambda
  int window = 100, horizon = 50;      // forecasters: W and P
  int classifier_window = 10;          // classifier: the sliding window it is trained for
  int stride = 10;                     // samples between consecutive training windows
  int epochs = 20, batch = 64, patience = 3;
  double learning_rate = 1e-3;
  // constant, or cosine: from learning_rate to 0 over the planned batches
  training::lr_schedule lr_schedule = training::lr_schedule::constant;
  // forecaster: what the output head predicts, the normalised one-step difference or its change
  // from the last token's difference; docs/models.md
  runtime::forecast_target target = runtime::forecast_target::difference;
  // forecaster: the scale one-step differences are measured in, global (delta_std per channel)
  // or per_label (each label's own RMS difference per channel, clamped; docs/models.md)
  runtime::delta_scaling delta_scaling = runtime::delta_scaling::global;
  double validation = 0.1;             // fraction of the training trajectories held out
  int max_trajectories = 0;            // per label, 0 for all (tiny runs and tests)
  // forecaster: global (one scale per channel), per_label (residuals scaled per (label,
  // channel)) or sqrt_per_label (by the square root of the per-label factor); docs/models.md
  training::loss_weighting loss_weighting = training::loss_weighting::global;
  // forecaster: start from this model file's weights and normalisation instead of a random
  // initialisation (same architecture, sizes, W, P, channels and labels); empty for none
  std::filesystem::path init;
  std::uint64_t seed = 1;
  int threads = 1;
  transformer_size size;
  std::string command;                 // recorded in the metadata
  bool progress = true;            // report epochs on the progress stream
  bool progress_in_place = false;  // and a bar rewritten after every batch (a terminal)
};

struct epoch_record {
  int epoch = 0;
  double train_loss = 0, validation_loss = 0, seconds = 0;
};

// Test-split figures of a trained model (computed after training, which never reads the test
// split). Forecasters: per label and channel, the RMSE pooled over every forecast sample of the
// label's trajectories (runtime::forecast_along on each) and the mean
// Pearson correlation of forecast and truth over the P steps of each window (windows every
// `stride` samples); classifiers: per class, the accuracy of the majority vote of the sliding
// windows and of the whole-trajectory prefix.
struct test_figures {
  std::string label;
  std::size_t trajectories = 0;
  std::vector<double> rmse, pcc;            // per channel (forecasters)
  double vote_accuracy = 0, prefix_accuracy = 0;  // classifiers
};

struct train_report {
  std::vector<test_figures> test;
  std::vector<epoch_record> epochs;
  int best_epoch = 0;                    // 0: no epoch improved on the --init model
  double initial_validation_loss = 0;    // of the --init model, before training
  std::vector<test_figures> validation;  // forecasters: the test figures on the validation part
  std::size_t train_windows = 0, validation_windows = 0;
  std::string training_data;  // the checksum recorded in the model
};

// The Adam rate of batch `batch` (from 0) of epoch `epoch` (from 1): options.learning_rate with
// the constant schedule; with cosine, learning_rate * (1 + cos(pi k / K)) / 2 for batch k of the
// K = epochs * batches_per_epoch planned batches (planned even if early stopping ends sooner).
double scheduled_learning_rate(const train_options& options, int epoch, std::size_t batch, std::size_t batches_per_epoch);

// Trains and writes options.output atomically. Returns a sentence naming the file, label or
// option on failure (nothing written); a set `*interrupted` stops training at the next batch
// and nothing is written.
std::optional<std::string> train(const train_options& options, train_report& report, std::ostream& progress,
                                 const volatile bool* interrupted = nullptr);

// libtorch inference on a model file, written independently of the Eigen code (no KV cache: the
// whole sequence is re-run each step). For parity tests and benchmarks.
std::vector<float> torch_forecast(const runtime::model_file& m, std::span<const float> history, int label, int steps);
std::vector<float> torch_classify(const runtime::model_file& m, std::span<const float> window);
// libtorch's intra-op threads (benchmarks compare one thread with one thread).
void set_torch_threads(int threads);
// Loads the weights once for repeated torch inference (benchmarks).
class torch_model {
 public:
  explicit torch_model(const runtime::model_file& m);
  ~torch_model();
  std::vector<float> forecast(std::span<const float> history, int label, int steps);
  std::vector<float> classify(std::span<const float> window);

 private:
  struct impl;
  impl* impl_;
};

}  // namespace maherp::training
