// Timeline rendering speed: a 10-minute, 100 Hz recording with 3 levels, 2 streams, two tracks and
// belief strips, drawn at 1600 px width (target: under 200 ms).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>

#include "maherp/runtime/intervals.hpp"
#include "maherp/timeline/timeline.hpp"

namespace {

using namespace maherp;

// Level 0: movements on each hand; level 1: actions on each hand; level 2: the task (no stream).
// "inferred" is "truth" with jittered boundaries and confidences; beliefs follow the inferred
// level-0 label of each hand with some mass spread over the others.
runtime::intervals_file synthetic_recording(double seconds, double hz) {
  runtime::intervals_file f;
  f.task = "bench";
  f.dt = 1.0 / hz;
  const auto n = static_cast<std::int64_t>(seconds * hz);
  std::mt19937 rng(7);
  const std::vector<std::string> movements = {"reach", "grasp", "transport", "release", "idle"};
  const std::vector<std::string> actions = {"fetch", "place", "rest"};
  runtime::track truth{"truth", {}}, inferred{"inferred", {}};
  auto add_level = [&](int level, std::optional<std::string> stream,
                       const std::vector<std::string>& labels, int min_len, int max_len) {
    std::uniform_int_distribution<int> len(min_len, max_len), jitter(-8, 8);
    std::uniform_real_distribution<double> conf(0.4, 1.0);
    std::int64_t t = 0, t_inf = 0;
    std::size_t k = 0;
    while (t < n) {
      std::int64_t end = std::min<std::int64_t>(n, t + len(rng));
      const std::string& label = labels[k++ % labels.size()];
      truth.intervals.push_back({label, level, stream, t, end, 1.0});
      std::int64_t e_inf = end == n ? n : std::clamp<std::int64_t>(end + jitter(rng), t_inf + 1, n);
      inferred.intervals.push_back({label, level, stream, t_inf, e_inf, conf(rng)});
      t = end;
      t_inf = e_inf;
    }
  };
  for (const char* hand : {"left_hand", "right_hand"}) {
    add_level(0, hand, movements, 40, 160);
    add_level(1, hand, actions, 300, 900);
  }
  add_level(2, std::nullopt, {"assemble", "inspect"}, 3000, 9000);
  for (const char* hand : {"left_hand", "right_hand"}) {
    runtime::beliefs b;
    b.track = "inferred";
    b.stream = hand;
    b.labels = movements;
    b.start = 0;
    b.values.assign(static_cast<std::size_t>(n) * movements.size(), 0.0);
    for (const auto& iv : inferred.intervals) {
      if (iv.level != 0 || iv.stream != b.stream) continue;
      std::size_t col = static_cast<std::size_t>(
          std::find(movements.begin(), movements.end(), iv.label) - movements.begin());
      for (std::int64_t s = iv.start; s < iv.end; ++s) {
        for (std::size_t c = 0; c < movements.size(); ++c) {
          b.values[static_cast<std::size_t>(s) * movements.size() + c] = c == col ? 0.8 : 0.05;
        }
      }
    }
    f.belief_sets.push_back(std::move(b));
  }
  f.tracks = {std::move(truth), std::move(inferred)};
  return f;
}

void bm_render_ten_minutes(benchmark::State& state) {
  const auto file = synthetic_recording(600, 100);
  timeline::render_options options;
  options.width = 1600;
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto png = timeline::render_timeline(file, options);
    if (!png) {
      state.SkipWithError(png.error().c_str());
      return;
    }
    bytes = png->size();
    benchmark::DoNotOptimize(bytes);
  }
  auto layout = timeline::compute_layout(file, options);
  state.counters["png_kib"] = static_cast<double>(bytes) / 1024.0;
  state.counters["height_px"] = layout ? layout->height : 0;
  state.counters["rows"] = layout ? static_cast<double>(layout->rows.size()) : 0;
}
BENCHMARK(bm_render_ten_minutes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void bm_layout_only(benchmark::State& state) {
  const auto file = synthetic_recording(600, 100);
  for (auto _ : state) {
    auto layout = timeline::compute_layout(file, {});
    benchmark::DoNotOptimize(layout);
  }
}
BENCHMARK(bm_layout_only)->Unit(benchmark::kMillisecond);

void bm_write_and_parse_intervals(benchmark::State& state) {
  const auto file = synthetic_recording(600, 100);
  for (auto _ : state) {
    auto text = runtime::write_intervals(file);
    auto back = runtime::parse_intervals(text);
    benchmark::DoNotOptimize(back);
  }
}
BENCHMARK(bm_write_and_parse_intervals)->Unit(benchmark::kMillisecond);

}  // namespace
