// Predictor inference: one 50-step forecast and one classification (10-sample window, 251-sample
// prefix) with Eigen, and the same weights through libtorch in the same run when training is built.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "maherp/runtime/predictors.hpp"
#ifdef MAHERP_HAVE_training
#include "maherp/training/training.hpp"
#endif

namespace {

using namespace maherp::runtime;

// The shipped size: d_model 32, 4 heads, 2 layers, FFN 64; W = 100, P = 50; 9 labels.
model_file make(std::string_view arch, int length) {
  model_file m;
  m.metadata["architecture"] = std::string(arch);
  std::vector<std::string> labels;
  for (int i = 0; i < (arch == transformer_forecaster_name ? 9 : 3); ++i) labels.push_back("l" + std::to_string(i));
  m.metadata["labels"] = json_string_list(labels);
  m.metadata["channels"] = json_string_list({"q1", "q2", "q3"});
  m.metadata["window"] = arch == transformer_forecaster_name ? "100" : "10";
  if (arch == transformer_forecaster_name)
    m.metadata["horizon"] = "50";
  else
    m.metadata["max_length"] = std::to_string(length);
  m.metadata["d_model"] = "32";
  m.metadata["heads"] = "4";
  m.metadata["layers"] = "2";
  m.metadata["ffn"] = "64";
  m.metadata["normalisation_mean"] = json_number_list({0.3, 0.2, 1.2});
  m.metadata["normalisation_std"] = json_number_list({0.3, 0.3, 0.3});
  m.metadata["normalisation_delta_std"] = json_number_list({0.002, 0.002, 0.002});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> u(-0.15f, 0.15f);
  auto want = expected_tensors(m, "bench");
  if (!want) throw std::runtime_error(want.error());
  for (const auto& [name, shape] : *want.value) {
    std::size_t n = 1;
    for (auto d : shape) n *= std::size_t(d);
    std::vector<float> v(n);
    for (auto& x : v) x = u(rng);
    if (name == "residual_covariance")
      for (std::size_t i = 0; i < n; ++i) v[i] = (i % 9) % 4 == 0 ? 1e-4f : 0.0f;
    if (name == "prior")
      for (auto& x : v) x = 1.0f / float(n);
    m.put(name, shape, std::move(v));
  }
  return m;
}

std::vector<float> series(int n) {
  std::vector<float> h(std::size_t(n) * 3);
  for (int t = 0; t < n; ++t)
    for (int j = 0; j < 3; ++j) h[std::size_t(t) * 3 + j] = float(0.3 + 0.3 * std::tanh(0.02 * (t - 80) + j));
  return h;
}

void BM_eigen_forecast(benchmark::State& state) {
  auto f = make_forecaster(make(transformer_forecaster_name, 0), "bench");
  auto h = series(100);
  std::vector<float> out(std::size_t(state.range(0)) * 3);
  for (auto _ : state) {
    (*f.value)->forecast(h, 2, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_eigen_forecast)->Arg(50)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_eigen_classify(benchmark::State& state) {
  auto c = make_classifier(make(transformer_classifier_name, 251), "bench");
  auto w = series(int(state.range(0)));
  std::vector<float> p(3);
  for (auto _ : state) {
    (*c.value)->classify(w, p);
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_eigen_classify)->Arg(10)->Arg(251)->Unit(benchmark::kMicrosecond);

#ifdef MAHERP_HAVE_training
void BM_torch_forecast(benchmark::State& state) {
  maherp::training::set_torch_threads(1);
  maherp::training::torch_model t(make(transformer_forecaster_name, 0));
  auto h = series(100);
  for (auto _ : state) benchmark::DoNotOptimize(t.forecast(h, 2, int(state.range(0))));
}
BENCHMARK(BM_torch_forecast)->Arg(50)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_torch_classify(benchmark::State& state) {
  maherp::training::set_torch_threads(1);
  maherp::training::torch_model t(make(transformer_classifier_name, 251));
  auto w = series(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(t.classify(w));
}
BENCHMARK(BM_torch_classify)->Arg(10)->Arg(251)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
