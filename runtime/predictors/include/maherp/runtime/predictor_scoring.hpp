// Scores a predictor along one recorded trajectory: forecasts from every window start (RMSE and
// Pearson correlation per channel, as `maherp train` reports them) and classification by the
// majority vote of sliding windows and by the whole prefix.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "maherp/runtime/predictors.hpp"

namespace maherp::runtime {

// The forecasts of one trajectory: a forecast of `steps` samples from the W samples before each
// start s (s = 0, stride, 2 stride, ... while s + W + steps <= T), compared with the truth.
struct trajectory_forecasts {
  int window = 0, steps = 0, stride = 0, channels = 0;
  std::vector<std::size_t> starts;  // the first history sample of each forecast
  // starts.size() x steps x C, row-major: forecast i predicts samples starts[i] + W + s.
  std::vector<float> predictions;
  // Per channel: the RMSE pooled over every forecast sample of every forecast (not a mean of
  // per-forecast RMSEs), and the mean over the forecasts of the Pearson correlation of forecast and
  // truth over their `steps` samples (forecasts where it is undefined, runtime/statistics.hpp, do
  // not count; 0 when none counts).
  std::vector<double> rmse, pcc;
  std::vector<std::size_t> pcc_count;  // per channel, the forecasts the mean is over
};

// trajectory: T x C row-major (C = the model's channels). Fails with a sentence when T < W + steps,
// the trajectory holds a non-finite value, the label or sizes are wrong, or stride < 1.
// steps 0 means the model's horizon P.
std::optional<std::string> forecast_along(forecaster& model, std::span<const double> trajectory, int label,
                                          int stride, int steps, trajectory_forecasts& result);

// The classes a classifier gives one trajectory (indices into info().labels).
struct trajectory_classes {
  int vote = -1;    // the majority vote over every sliding window (stride 1; ties: lowest index)
  int prefix = -1;  // the whole trajectory (up to max_length samples) as one prefix
  std::vector<std::size_t> votes;  // per class
};

// trajectory: T x C row-major; window: the sliding window (0: the model's window).
std::optional<std::string> classify_along(classifier& model, std::span<const double> trajectory, int window,
                                          trajectory_classes& result);

}  // namespace maherp::runtime
