// Language server latencies on the bundled assembly task: the fast diagnostics after a change, the
// consistency result after a change, and completion.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

#include "maherp/lsp/server.hpp"

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string uri = "file://" MAHERP_SOURCE_DIR "/tasks/assembly.task";

nlohmann::json change(std::int64_t version, const std::string& text) {
  return {{"jsonrpc", "2.0"},
          {"method", "textDocument/didChange"},
          {"params",
           {{"textDocument", {{"uri", uri}, {"version", version}}},
            {"contentChanges", {{{"text", text}}}}}}};
}

// A server whose output is serialised as for stdout and then dropped.
struct fixture {
  std::size_t bytes = 0;
  maherp::lsp::server s;
  std::string text = read(MAHERP_SOURCE_DIR "/tasks/assembly.task");
  // The same task with one more comment: each change is a new version with different text.
  std::string edited = text + "// edited\n";
  explicit fixture(maherp::lsp::server_options o)
      : s([this](const nlohmann::json& m) { bytes += m.dump().size(); }, o) {
    s.handle({{"jsonrpc", "2.0"},
              {"id", 0},
              {"method", "initialize"},
              {"params", {{"capabilities", nlohmann::json::object()}}}});
    s.handle({{"jsonrpc", "2.0"},
              {"method", "textDocument/didOpen"},
              {"params",
               {{"textDocument",
                 {{"uri", uri}, {"languageId", "task"}, {"version", 1}, {"text", text}}}}}});
  }
};

// didChange to the published fast diagnostics (parse and every check but the consistency pass).
void BM_lsp_fast_diagnostics_after_change(benchmark::State& state) {
  maherp::lsp::server_options o;
  o.consistency = false;
  fixture f(o);
  std::int64_t v = 2;
  for (auto _ : state) {
    f.s.handle(change(v, v % 2 ? f.text : f.edited));
    ++v;
  }
  benchmark::DoNotOptimize(f.bytes);
}
BENCHMARK(BM_lsp_fast_diagnostics_after_change)->Unit(benchmark::kMillisecond);

// didChange to the consistency pass's diagnostics: fast checks, their publication, then the pass,
// run inline here so that the time is the whole wait for the second publication.
void BM_lsp_consistency_result_after_change(benchmark::State& state) {
  maherp::lsp::server_options o;
  o.async_consistency = false;
  fixture f(o);
  std::int64_t v = 2;
  for (auto _ : state) {
    f.s.handle(change(v, v % 2 ? f.text : f.edited));
    ++v;
  }
  benchmark::DoNotOptimize(f.bytes);
}
BENCHMARK(BM_lsp_consistency_result_after_change)->Unit(benchmark::kMillisecond);

// Completion of a slot's label (`r: ` in composite pick), request to response.
void BM_lsp_completion(benchmark::State& state) {
  maherp::lsp::server_options o;
  o.consistency = false;
  fixture f(o);
  nlohmann::json req = {
      {"jsonrpc", "2.0"},
      {"id", 1},
      {"method", "textDocument/completion"},
      {"params",
       {{"textDocument", {{"uri", uri}}}, {"position", {{"line", 24}, {"character", 9}}}}}};
  for (auto _ : state) f.s.handle(req);
  benchmark::DoNotOptimize(f.bytes);
}
BENCHMARK(BM_lsp_completion)->Unit(benchmark::kMicrosecond);

// Hover on composite mount_gear with its propagated relation matrix.
void BM_lsp_hover_composite(benchmark::State& state) {
  maherp::lsp::server_options o;
  o.async_consistency = false;
  fixture f(o);
  nlohmann::json req = {
      {"jsonrpc", "2.0"},
      {"id", 1},
      {"method", "textDocument/hover"},
      {"params",
       {{"textDocument", {{"uri", uri}}}, {"position", {{"line", 48}, {"character", 15}}}}}};
  for (auto _ : state) f.s.handle(req);
  benchmark::DoNotOptimize(f.bytes);
}
BENCHMARK(BM_lsp_hover_composite)->Unit(benchmark::kMicrosecond);

}  // namespace
