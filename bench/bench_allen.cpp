// Closure and full-consistency times of the Allen engine on Nebel's model A(n, d, 6.5) networks.
//
// Each point generates a fixed set of networks (seeds 1..K, the same files `maherp allen
// --generate --nodes N --degree D --seed 1 --count K` writes) and times each network on its own,
// in thread CPU time (robust on a loaded machine); a network's time is the smallest over the
// benchmark's iterations. Counters: median_ms and max_ms over the networks, consistent = fraction
// of networks found consistent (closure alone: fraction without an empty relation). The main
// series use the fastest closure kernel of the processor; the *_by_kernel series repeat two
// points with each kernel (0 portable, 1 avx2, 2 avx512; skipped where the processor lacks it).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <optional>
#include <vector>

#include "maherp/compiler/allen/closure.hpp"
#include "maherp/compiler/allen/generator.hpp"
#include "maherp/compiler/allen/solver.hpp"

namespace {

namespace allen = maherp::compiler::allen;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

std::vector<allen::network> networks(int n, double d, int count) {
  std::vector<allen::network> out;
  for (int k = 1; k <= count; ++k)
    out.push_back(allen::generate({n, d, 6.5, static_cast<std::uint64_t>(k)}));
  return out;
}

void report(benchmark::State& state, std::vector<double> best, int consistent) {
  std::sort(best.begin(), best.end());
  const std::size_t m = best.size();
  const double median = m % 2 ? best[m / 2] : (best[m / 2 - 1] + best[m / 2]) / 2;
  state.counters["median_ms"] = median * 1e3;
  state.counters["max_ms"] = best.back() * 1e3;
  state.counters["consistent"] = static_cast<double>(consistent) / static_cast<double>(m);
  state.counters["networks"] = static_cast<double>(m);
}

// The kernel of a point: its third argument when there is one, else the fastest.
std::optional<allen::closure_kernel> kernel_of(benchmark::State& state) {
  if (state.range(2) < 0) return std::nullopt;
  const auto k = static_cast<allen::closure_kernel>(state.range(2));
  if (!allen::path_consistency::kernel_available(k)) {
    state.SkipWithError("this processor does not run the kernel");
    return std::nullopt;
  }
  return k;
}

void closure(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double d = static_cast<double>(state.range(1));
  const auto kernel = kernel_of(state);
  if (state.error_occurred()) return;
  const auto nets = networks(n, d, 10);
  (void)allen::algebra();
  allen::path_consistency pc;
  if (kernel) pc.use_kernel(*kernel);
  std::vector<double> best(nets.size(), 1e300);
  int consistent = 0;
  for (auto _ : state) {
    consistent = 0;
    for (std::size_t k = 0; k < nets.size(); ++k) {
      allen::network copy = nets[k];
      const double t0 = cpu_seconds();
      const auto r = pc.run(copy);
      best[k] = std::min(best[k], cpu_seconds() - t0);
      consistent += r.consistent;
      benchmark::DoNotOptimize(r);
    }
  }
  report(state, best, consistent);
}

void full_consistency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double d = static_cast<double>(state.range(1));
  const auto kernel = kernel_of(state);
  if (state.error_occurred()) return;
  const auto nets = networks(n, d, n >= 100 ? 10 : 20);
  (void)allen::split(allen::split_class::ord_horn, allen::relation::universal());
  allen::search_options options;
  options.want_scenario = false;
  options.kernel = kernel;
  std::vector<double> best(nets.size(), 1e300);
  int consistent = 0;
  for (auto _ : state) {
    consistent = 0;
    for (std::size_t k = 0; k < nets.size(); ++k) {
      const double t0 = cpu_seconds();
      const auto r = allen::solve(nets[k], options);
      best[k] = std::min(best[k], cpu_seconds() - t0);
      consistent += r.result == allen::verdict::consistent;
      benchmark::DoNotOptimize(r);
    }
  }
  report(state, best, consistent);
}

void closure_points(benchmark::internal::Benchmark* b) {
  for (int n : {50, 100, 200, 500})
    for (int d : {4, 8, 10, 14}) b->Args({n, d, -1});
}

void solve_points(benchmark::internal::Benchmark* b) {
  for (int n : {20, 50, 100})
    for (int d : {4, 8, 10, 14}) b->Args({n, d, -1});
}

void closure_kernel_points(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 3; ++k)
    for (int n : {100, 500}) b->Args({n, 10, k});
}

void solve_kernel_points(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 3; ++k)
    for (int d : {8, 10}) b->Args({100, d, k});
}

}  // namespace

BENCHMARK(closure)
    ->Apply(closure_points)
    ->ArgNames({"n", "d", "kernel"})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(full_consistency)
    ->Apply(solve_points)
    ->ArgNames({"n", "d", "kernel"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(closure)
    ->Name("closure_by_kernel")
    ->Apply(closure_kernel_points)
    ->ArgNames({"n", "d", "kernel"})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(full_consistency)
    ->Name("full_consistency_by_kernel")
    ->Apply(solve_kernel_points)
    ->ArgNames({"n", "d", "kernel"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
