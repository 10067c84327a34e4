// One filter step: single stream against L and D (with a naive O(L^2 D) forward in the same run
// for the ratio), with the fixed-lag recognition and its confidences, and the bundled coffee and
// assembly tasks in exact and factorised mode.
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "maherp/compiler/check.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/recognition_file.hpp"
#include "bundled_task.hpp"

namespace {

namespace g = maherp::grammar;
namespace c = maherp::compiler;
namespace r = maherp::runtime;

// One stream of L labels, durations on [D/3, D] with a random pmf, full random transitions.
r::tables random_stream(int L, int D, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  r::tables t;
  t.task = "bench";
  t.dt = 0.01;
  r::level_table l0;
  l0.name = "level0";
  r::stream_table st;
  st.name = "s";
  for (int i = 0; i < L; ++i) {
    r::label_table lt;
    lt.name = "l" + std::to_string(i);
    lt.stream = 0;
    lt.duration.min = std::max(1, D / 3);
    lt.duration.max = D;
    for (int d = lt.duration.min; d <= D; ++d) lt.duration.pmf.push_back(u(rng));
    double z = 0;
    for (double p : lt.duration.pmf) z += p;
    for (double& p : lt.duration.pmf) p /= z;
    r::derive_duration(lt.duration);
    st.labels.push_back(i);
    l0.labels.push_back(i);
    t.labels.push_back(lt);
    st.initial.push_back(1.0 / L);
  }
  for (int i = 0; i < L; ++i) {
    std::vector<double> row;
    double z = 0;
    for (int n = 0; n <= L; ++n) z += row.emplace_back(n == L ? 0.01 : u(rng));
    for (double& p : row) st.transitions.push_back(p / z);
  }
  t.streams.push_back(st);
  t.levels.push_back(l0);
  t.admissible.masks.assign(static_cast<std::size_t>(L * L), r::all_relations);
  return t;
}

std::vector<std::vector<double>> random_evidence(const r::tables& t, int T, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(-2.0, 1.5);
  std::vector<std::vector<double>> ev(static_cast<std::size_t>(T),
                                      std::vector<double>(t.label_count()));
  for (auto& row : ev)
    for (double& x : row) x = g(rng);
  return ev;
}

void bm_step_single(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0)), D = static_cast<int>(state.range(1));
  const auto t = random_stream(L, D, 1);
  const auto ev = random_evidence(t, 4096, 2);
  r::filter f(t);
  std::size_t k = 0;
  for (auto _ : state) {
    f.step(ev[k++ & 4095]);
    benchmark::DoNotOptimize(f.log_evidence());
  }
  state.counters["states"] = static_cast<double>(L * D);
}
BENCHMARK(bm_step_single)
    ->ArgsProduct({{5, 9, 20, 50}, {50, 100, 300, 500}})
    ->Unit(benchmark::kMicrosecond);

// The naive forward over (label, run length): every state's transitions to every label, O(L^2 D).
void bm_step_naive(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0)), D = static_cast<int>(state.range(1));
  const auto t = random_stream(L, D, 1);
  const auto ev = random_evidence(t, 4096, 2);
  const auto& st = t.streams[0];
  std::vector<double> a(static_cast<std::size_t>(L * D), 0.0), b(a.size()), hz(a.size());
  for (int i = 0; i < L; ++i) {
    const auto& d = t.labels[static_cast<std::size_t>(i)].duration;
    for (int rr = 1; rr <= D; ++rr)
      hz[static_cast<std::size_t>(i * D + rr - 1)] =
          rr < d.min ? 0.0 : d.hazard[static_cast<std::size_t>(rr - d.min)];
    a[static_cast<std::size_t>(i * D)] = st.initial[static_cast<std::size_t>(i)];
  }
  double ended = 0, logz = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    std::fill(b.begin(), b.end(), 0.0);
    double nb_ended = ended;
    for (int i = 0; i < L; ++i)
      for (int rr = 0; rr < D; ++rr) {
        const double m = a[static_cast<std::size_t>(i * D + rr)];
        const double h = hz[static_cast<std::size_t>(i * D + rr)];
        if (rr + 1 < D) b[static_cast<std::size_t>(i * D + rr + 1)] += m * (1 - h);
        for (int n = 0; n < L; ++n)
          b[static_cast<std::size_t>(n * D)] +=
              m * h * st.transition(static_cast<std::size_t>(i), static_cast<std::size_t>(n));
        nb_ended += m * h * st.end_probability(static_cast<std::size_t>(i));
      }
    const auto& row = ev[k++ & 4095];
    double z = nb_ended;
    for (int i = 0; i < L; ++i) {
      const double f = std::exp(row[static_cast<std::size_t>(i)]);
      for (int rr = 0; rr < D; ++rr) z += (b[static_cast<std::size_t>(i * D + rr)] *= f);
    }
    for (double& x : b) x /= z;
    ended = nb_ended / z;
    logz += std::log(z);
    std::swap(a, b);
    benchmark::DoNotOptimize(logz);
  }
}
BENCHMARK(bm_step_naive)->Args({9, 300})->Args({50, 500})->Unit(benchmark::kMicrosecond);

// One step with filter_options::lag = k (L = 9, D = 300), the fixed-lag labels read after it;
// with read = 1 also their posterior P(label at t - k | X_0:t) (the backward pass over the last
// k samples).
void bm_step_lag(benchmark::State& state) {
  const int lag = static_cast<int>(state.range(0));
  const bool read = state.range(1) != 0;
  const auto t = random_stream(9, 300, 1);
  const auto ev = random_evidence(t, 4096, 2);
  r::filter_options o;
  o.lag = lag;
  r::filter f(t, o);
  std::size_t k = 0;
  for (; k < static_cast<std::size_t>(lag) + 1; ++k) f.step(ev[k]);
  for (auto _ : state) {
    f.step(ev[k++ & 4095]);
    benchmark::DoNotOptimize(r::fixed_lag_labels(f).data());
    if (read) benchmark::DoNotOptimize(f.fixed_lag_posterior(0).data());  // fixed-lag smoothing
  }
}
BENCHMARK(bm_step_lag)
    ->ArgsProduct({{10, 100}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);


void bm_task(benchmark::State& state, const std::string& name, r::filter_mode mode) {
  static std::map<std::string, r::tables> cache;
  if (!cache.count(name)) cache[name] = maherp::bench::compile_bundled_task(name);
  const auto& t = cache[name];
  if (t.streams.empty()) {
    state.SkipWithError("task did not compile");
    return;
  }
  r::filter_options o;
  o.mode = mode;
  r::filter f(t, o);
  if (f.mode() != mode && mode != r::filter_mode::automatic) {
    state.SkipWithError("the forced mode fell back (see notes)");
    return;
  }
  const auto ev = random_evidence(t, 1024, 3);
  std::size_t k = 0;
  for (auto _ : state) {
    f.step(ev[k++ & 1023]);
    benchmark::DoNotOptimize(f.log_evidence());
  }
  state.counters["product_states"] = static_cast<double>(f.product_state_count());
}
BENCHMARK_CAPTURE(bm_task, coffee_factorised, "coffee", r::filter_mode::factorised)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_task, assembly_factorised, "assembly", r::filter_mode::factorised)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_task, coffee_exact, "coffee", r::filter_mode::exact)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_task, assembly_exact, "assembly", r::filter_mode::exact)
    ->Unit(benchmark::kMillisecond);

// One `reaching` step followed by the reads `maherp filter` makes for its belief strips.
void bm_reaching_step_beliefs(benchmark::State& state) {
  static const r::tables t = maherp::bench::compile_bundled_task("reaching");
  if (t.streams.empty()) {
    state.SkipWithError("task did not compile");
    return;
  }
  const auto ev = random_evidence(t, 4096, 5);
  r::filter f(t);
  std::size_t k = 0;
  for (auto _ : state) {
    f.step(ev[k++ & 4095]);
    benchmark::DoNotOptimize(f.label_posterior(0).data());
    benchmark::DoNotOptimize(f.stream_ended_probability(0));
    benchmark::DoNotOptimize(f.composite_active(1).data());
  }
}
BENCHMARK(bm_reaching_step_beliefs)->Unit(benchmark::kMicrosecond);

// What `maherp filter` does over one minute of `reaching` evidence at 250 Hz (15 000 samples,
// random scores): stepping, reading every sample's beliefs, the MAP segmentation with its
// smoothed confidences and the prediction (no file reading or writing).
void bm_reaching_recognition(benchmark::State& state) {
  static const r::tables t = maherp::bench::compile_bundled_task("reaching");
  if (t.streams.empty()) {
    state.SkipWithError("task did not compile");
    return;
  }
  const int T = 15000;
  const auto rows = random_evidence(t, T, 4);
  r::evidence_table ev;
  ev.label_count = t.label_count();
  ev.values.reserve(static_cast<std::size_t>(T) * t.label_count());
  for (const auto& row : rows) ev.values.insert(ev.values.end(), row.begin(), row.end());
  r::recognition_options o;
  o.horizon = 250;
  for (auto _ : state) {
    auto res = r::run_recognition(t, ev, o);
    benchmark::DoNotOptimize(res.log_evidence);
  }
  state.counters["samples"] = T;
}
BENCHMARK(bm_reaching_recognition)->Unit(benchmark::kMillisecond);

}  // namespace
