// Scoring a forecaster or classifier along one trajectory (predictor_scoring.hpp).
#include "maherp/runtime/predictor_scoring.hpp"

#include <algorithm>
#include <cmath>

#include "maherp/runtime/statistics.hpp"

namespace maherp::runtime {

namespace {

std::optional<std::string> check_trajectory(std::span<const double> trajectory, std::size_t C) {
  if (C == 0 || trajectory.size() % C != 0)
    return "the trajectory must hold whole samples of " + std::to_string(C) + " channels";
  for (double v : trajectory)
    if (!std::isfinite(v)) return std::string("the trajectory holds a value that is not finite");
  return std::nullopt;
}

}  // namespace

std::optional<std::string> forecast_along(forecaster& model, std::span<const double> trajectory, int label,
                                          int stride, int steps, trajectory_forecasts& r) {
  const auto& info = model.info();
  const std::size_t C = info.channels.size();
  if (auto e = check_trajectory(trajectory, C)) return e;
  if (label < 0 || std::size_t(label) >= info.labels.size())
    return "label index " + std::to_string(label) + " is not one of the model's " + std::to_string(info.labels.size()) + " labels";
  if (stride < 1) return std::string("the stride must be at least 1");
  if (steps == 0) steps = info.horizon;
  if (steps < 0 || steps > info.horizon)
    return "a forecast gives 1 to P = " + std::to_string(info.horizon) + " steps, not " + std::to_string(steps);
  const std::size_t T = trajectory.size() / C, W = std::size_t(info.window), P = std::size_t(steps);
  if (T < W + P)
    return "the trajectory has " + std::to_string(T) + " samples, fewer than W + P = " + std::to_string(W) + " + " +
           std::to_string(P) + " = " + std::to_string(W + P);
  r = trajectory_forecasts{};
  r.window = int(W), r.steps = int(P), r.stride = stride, r.channels = int(C);
  for (std::size_t s = 0; s + W + P <= T; s += std::size_t(stride)) r.starts.push_back(s);
  r.predictions.assign(r.starts.size() * P * C, 0.0f);
  std::vector<float> history(W * C);
  std::vector<pooled_rmse> se(C);
  std::vector<double> pcc_sum(C, 0.0), pred(P), truth(P);
  r.pcc_count.assign(C, 0);
  for (std::size_t i = 0; i < r.starts.size(); ++i) {
    const std::size_t s = r.starts[i];
    for (std::size_t k = 0; k < W * C; ++k) history[k] = float(trajectory[s * C + k]);
    std::span<float> out(r.predictions.data() + i * P * C, P * C);
    if (auto e = model.forecast(history, label, out)) return e;
    for (std::size_t j = 0; j < C; ++j) {
      for (std::size_t t = 0; t < P; ++t) {
        pred[t] = out[t * C + j];
        truth[t] = trajectory[(s + W + t) * C + j];
        se[j].add(pred[t], truth[t]);
      }
      if (const auto c = pearson_correlation(pred, truth)) pcc_sum[j] += *c, ++r.pcc_count[j];
    }
  }
  for (std::size_t j = 0; j < C; ++j) {
    r.rmse.push_back(*se[j].value());  // T >= W + P: at least one forecast of P >= 1 samples
    r.pcc.push_back(r.pcc_count[j] ? pcc_sum[j] / double(r.pcc_count[j]) : 0.0);
  }
  return std::nullopt;
}

std::optional<std::string> classify_along(classifier& model, std::span<const double> trajectory, int window,
                                          trajectory_classes& r) {
  const auto& info = model.info();
  const std::size_t C = info.channels.size(), L = info.labels.size();
  if (auto e = check_trajectory(trajectory, C)) return e;
  if (window == 0) window = info.window;
  if (window < 1 || window > info.max_length)
    return "the window must be 1 to " + std::to_string(info.max_length) + " samples, not " + std::to_string(window);
  const std::size_t T = trajectory.size() / C, n = std::size_t(window);
  if (T < n) return "the trajectory has " + std::to_string(T) + " samples, fewer than the window of " + std::to_string(n);
  std::vector<float> x(trajectory.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float(trajectory[i]);
  std::vector<float> p(L);
  r = trajectory_classes{};
  r.votes.assign(L, 0);
  for (std::size_t s = 0; s + n <= T; ++s) {
    if (auto e = model.classify(std::span<const float>(x.data() + s * C, n * C), p)) return e;
    ++r.votes[std::size_t(std::max_element(p.begin(), p.end()) - p.begin())];
  }
  r.vote = int(std::max_element(r.votes.begin(), r.votes.end()) - r.votes.begin());
  const std::size_t prefix = std::min(T, std::size_t(info.max_length));
  if (auto e = model.classify(std::span<const float>(x.data(), prefix * C), p)) return e;
  r.prefix = int(std::max_element(p.begin(), p.end()) - p.begin());
  return std::nullopt;
}

}  // namespace maherp::runtime
