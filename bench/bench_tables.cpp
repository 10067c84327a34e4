// Compile (front end, lowering, JSON) and load time of the tables of a synthetic 1000-label task,
// in the JSON form and in the binary encoding.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "maherp/compiler/check.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_json.hpp"
#include "synthetic_task.hpp"

namespace {

namespace g = maherp::grammar;
namespace c = maherp::compiler;
namespace r = maherp::runtime;

// 1000 labels on 4 streams with a transition row each, 200 composites of 3 slots.
const std::string& task_text() {
  static const std::string text = maherp::bench::synthetic_task(1000, 200);
  return text;
}

r::tables compile_once(bool consistency, benchmark::State& state) {
  g::source_manager sources;
  g::diagnostic_sink sink;
  c::check_options opts;
  opts.consistency = consistency;
  const auto& src = sources.add("synthetic.task", task_text());
  auto fe = c::parse_and_check(src, sink, opts);
  std::optional<r::tables> t;
  if (fe.checked && !sink.has_errors())
    t = c::lower(*fe.checked, {"synthetic.task", src.text()}, sink);
  if (!t) {
    state.SkipWithError("synthetic task has errors");
    return {};
  }
  return *t;
}

// The whole of `maherp compile` but the file write: parse, check (consistency included), lower
// and write the JSON text.
void bm_compile(benchmark::State& state) {
  for (auto _ : state) {
    auto t = compile_once(true, state);
    auto text = r::write_tables(t);
    benchmark::DoNotOptimize(text);
  }
}
BENCHMARK(bm_compile)->Unit(benchmark::kMillisecond);

// Lowering alone, on a checked model.
void bm_lower(benchmark::State& state) {
  g::source_manager sources;
  g::diagnostic_sink sink;
  const auto& src = sources.add("synthetic.task", task_text());
  auto fe = c::parse_and_check(src, sink, {});
  if (!fe.checked || sink.has_errors()) {
    state.SkipWithError("synthetic task has errors");
    return;
  }
  for (auto _ : state) {
    g::diagnostic_sink s2;
    auto t = c::lower(*fe.checked, {"synthetic.task", src.text()}, s2);
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(bm_lower)->Unit(benchmark::kMillisecond);

void bm_write_tables(benchmark::State& state) {
  const auto t = compile_once(true, state);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto text = r::write_tables(t);
    bytes = text.size();
    benchmark::DoNotOptimize(text);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(bm_write_tables)->Unit(benchmark::kMillisecond);

// What a robot application does at start-up: parse and validate the tables JSON.
void bm_load_tables(benchmark::State& state) {
  const std::string text = r::write_tables(compile_once(true, state));
  for (auto _ : state) {
    auto loaded = r::load_tables(text);
    if (!loaded.value) state.SkipWithError(loaded.error().c_str());
    benchmark::DoNotOptimize(loaded);
  }
  state.counters["bytes"] = static_cast<double>(text.size());
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(bm_load_tables)->Unit(benchmark::kMillisecond);

void bm_write_tables_binary(benchmark::State& state) {
  const auto t = compile_once(true, state);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto data = r::write_tables_binary(t);
    bytes = data.size();
    benchmark::DoNotOptimize(data);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(bm_write_tables_binary)->Unit(benchmark::kMillisecond);

// The same start-up from the binary encoding: checksum, decode, validate, check the logs.
void bm_load_tables_binary(benchmark::State& state) {
  const std::string data = r::write_tables_binary(compile_once(true, state));
  for (auto _ : state) {
    auto loaded = r::load_tables_binary(data);
    if (!loaded.value) state.SkipWithError(loaded.error().c_str());
    benchmark::DoNotOptimize(loaded);
  }
  state.counters["bytes"] = static_cast<double>(data.size());
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * data.size()));
}
BENCHMARK(bm_load_tables_binary)->Unit(benchmark::kMillisecond);

// What a robot's start-up does: load_tables_file on the binary file (read from the page cache,
// so this is the loader plus copying the bytes, not the disk).
void bm_load_tables_binary_file(benchmark::State& state) {
  const std::string data = r::write_tables_binary(compile_once(true, state));
  const auto path = std::filesystem::temp_directory_path() / "maherp-bench-tables.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
  }
  for (auto _ : state) {
    auto loaded = r::load_tables_file(path);
    if (!loaded.value) state.SkipWithError(loaded.error().c_str());
    benchmark::DoNotOptimize(loaded);
  }
  std::filesystem::remove(path);
  state.counters["bytes"] = static_cast<double>(data.size());
}
BENCHMARK(bm_load_tables_binary_file)->Unit(benchmark::kMillisecond);

// The share of the binary load that is the checksum.
void bm_binary_checksum_only(benchmark::State& state) {
  const std::string data = r::write_tables_binary(compile_once(true, state));
  const std::string_view payload = std::string_view(data).substr(r::tables_binary_header_size);
  for (auto _ : state) {
    auto sum = r::tables_binary_checksum(payload);
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * payload.size()));
}
BENCHMARK(bm_binary_checksum_only)->Unit(benchmark::kMillisecond);

// The share of either load that is validate_tables (the semantic rules) alone.
void bm_validate_tables_only(benchmark::State& state) {
  const auto t = compile_once(true, state);
  for (auto _ : state) {
    auto problem = r::validate_tables(t);
    if (problem) state.SkipWithError(problem->message().c_str());
    benchmark::DoNotOptimize(problem);
  }
}
BENCHMARK(bm_validate_tables_only)->Unit(benchmark::kMillisecond);

// The share of loading that is nlohmann_json's DOM parse alone (no conversion, no validation).
void bm_parse_json_only(benchmark::State& state) {
  const std::string text = r::write_tables(compile_once(true, state));
  for (auto _ : state) {
    auto doc = nlohmann::json::parse(text);
    benchmark::DoNotOptimize(doc);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(bm_parse_json_only)->Unit(benchmark::kMillisecond);

// The floor of any nlohmann-based loader: its SAX lexer with a handler that does nothing.
struct null_sax : nlohmann::json_sax<nlohmann::json> {
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }
};
void bm_sax_lexer_only(benchmark::State& state) {
  const std::string text = r::write_tables(compile_once(true, state));
  for (auto _ : state) {
    null_sax sax;
    bool ok = nlohmann::json::sax_parse(text, &sax);
    benchmark::DoNotOptimize(ok);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(bm_sax_lexer_only)->Unit(benchmark::kMillisecond);

// A bundled task's tables, for scale: what loading costs for a task of realistic size.
void bm_load_bundled_handover(benchmark::State& state) {
  g::source_manager sources;
  g::diagnostic_sink sink;
  std::ifstream in(std::string(MAHERP_SOURCE_DIR) + "/tasks/handover.task", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const auto& src = sources.add("tasks/handover.task", ss.str());
  auto fe = c::parse_and_check(src, sink, {});
  std::optional<r::tables> t;
  if (fe.checked && !sink.has_errors())
    t = c::lower(*fe.checked, {"tasks/handover.task", src.text()}, sink);
  if (!t) {
    state.SkipWithError("tasks/handover.task has errors");
    return;
  }
  const bool binary = state.range(0) == 1;
  const std::string text = binary ? r::write_tables_binary(*t) : r::write_tables(*t);
  for (auto _ : state) {
    auto loaded = binary ? r::load_tables_binary(text) : r::load_tables(text);
    benchmark::DoNotOptimize(loaded);
  }
  state.counters["bytes"] = static_cast<double>(text.size());
}
// Argument 0: the JSON form; 1: the binary encoding.
BENCHMARK(bm_load_bundled_handover)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// 30 s at 100 Hz of every stream, with the composite search.
void bm_sample_30s(benchmark::State& state) {
  const auto t = compile_once(true, state);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    r::sample_options o;
    o.seed = seed++;
    o.duration = 3000;
    auto res = r::sample_timeline(t, o);
    benchmark::DoNotOptimize(res);
  }
}
BENCHMARK(bm_sample_30s)->Unit(benchmark::kMillisecond);

}  // namespace
