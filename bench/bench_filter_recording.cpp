// The filter over a whole recording: 10 minutes of 250 Hz synthetic evidence of the bundled
// reaching task (150000 samples), each sample's stream and composite beliefs read out as the
// Python module's Filter.run does; the reference for the Python figure (python/bench).
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "maherp/compiler/check.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/evidence.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/recognition_file.hpp"
#include "maherp/runtime/sampler.hpp"
#include "bundled_task.hpp"

namespace {

namespace g = maherp::grammar;
namespace c = maherp::compiler;
namespace r = maherp::runtime;

// Seed, length and noise shared with python/bench/bench_filter.py.
constexpr std::uint64_t seed = 1;
constexpr std::int64_t samples = 150000;  // 600 s at 250 Hz
constexpr r::evidence_noise noise{1.0, 1.0};

struct recording {
  r::tables t;
  r::evidence_table e;
};

const recording& reaching() {
  static const recording rec = [] {
    recording out;
    out.t = maherp::bench::compile_bundled_task("reaching");
    if (out.t.streams.empty()) return out;
    r::sample_options o;
    o.seed = seed;
    o.duration = samples;
    auto truth = r::sample_timeline(out.t, o);
    if (!truth.failure.empty()) return out;
    out.e = r::synthetic_evidence(out.t, truth, samples, noise, seed);
    return out;
  }();
  return rec;
}

// One iteration: a filter built for the recording, every sample stepped, its beliefs copied out.
void bm_reaching_recording(benchmark::State& state, bool read_beliefs) {
  const auto& rec = reaching();
  if (rec.e.samples() != samples) {
    state.SkipWithError("the reaching task did not compile or sample");
    return;
  }
  const auto& t = rec.t;
  r::filter_options o;
  o.composite_samples = 0;
  o.history = samples;
  std::vector<double> out(static_cast<std::size_t>(samples) * (t.label_count() + 2));
  for (auto _ : state) {
    r::filter f(t, o);
    std::size_t k = 0;
    for (std::int64_t time = 0; time < samples; ++time) {
      f.step(rec.e.row(time));
      if (!read_beliefs) continue;
      for (std::size_t s = 0; s < t.streams.size(); ++s) {
        for (double p : f.label_posterior(static_cast<int>(s))) out[k++ % out.size()] = p;
        out[k++ % out.size()] = f.stream_ended_probability(static_cast<int>(s));
      }
      for (std::size_t h = 1; h < t.levels.size(); ++h)
        for (double p : f.composite_active(static_cast<int>(h))) out[k++ % out.size()] = p;
      out[k++ % out.size()] = f.log_evidence();
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::DoNotOptimize(f.log_evidence());
  }
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK_CAPTURE(bm_reaching_recording, beliefs, true)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(bm_reaching_recording, step_only, false)->Unit(benchmark::kMillisecond)->Iterations(1);

// `maherp filter`'s reading: the recording's evidence CSV (27 MB, as `maherp sample --evidence`
// writes it) parsed and checked.
void bm_reaching_evidence_parse(benchmark::State& state) {
  const auto& rec = reaching();
  if (rec.e.samples() != samples) {
    state.SkipWithError("the reaching task did not compile or sample");
    return;
  }
  const std::string csv = r::write_evidence(rec.t, rec.e);
  for (auto _ : state) {
    auto read = r::parse_evidence(csv, rec.t);
    if (!read) state.SkipWithError("the evidence did not parse");
    benchmark::DoNotOptimize(read.value);
  }
  state.counters["bytes"] = static_cast<double>(csv.size());
}
BENCHMARK(bm_reaching_evidence_parse)->Unit(benchmark::kMillisecond)->Iterations(1);

// `maherp filter`'s writing: the intervals file of the whole recording (tracks and belief
// blocks, 24 MB of JSON) as text.
void bm_reaching_write_recognition(benchmark::State& state) {
  const auto& rec = reaching();
  if (rec.e.samples() != samples) {
    state.SkipWithError("the reaching task did not compile or sample");
    return;
  }
  static const r::recognition_result res = [&] {
    r::recognition_options o;
    o.horizon = 250;
    return r::run_recognition(rec.t, rec.e, o);
  }();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = r::write_recognition(rec.t, res.file, res.contradiction_notes);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(bm_reaching_write_recognition)->Unit(benchmark::kMillisecond)->Iterations(1);

// The whole recognition of the recording as `maherp filter` runs it (stepping, belief strips,
// MAP segmentation with its smoothed confidences, prediction), without the files.
void bm_reaching_recording_recognition(benchmark::State& state) {
  const auto& rec = reaching();
  if (rec.e.samples() != samples) {
    state.SkipWithError("the reaching task did not compile or sample");
    return;
  }
  r::recognition_options o;
  o.horizon = 250;
  for (auto _ : state) {
    auto res = r::run_recognition(rec.t, rec.e, o);
    benchmark::DoNotOptimize(res.log_evidence);
  }
}
BENCHMARK(bm_reaching_recording_recognition)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
