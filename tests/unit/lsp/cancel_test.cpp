// The consistency worker abandons a running search when its document changes or closes, or the
// server stops: a slow search never holds up the next version's diagnostics or the exit.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "maherp/lsp/server.hpp"

namespace maherp::lsp {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// Ten disjoint one-second slots inside a nine-second hull: inconsistent, and with no search limit
// the search needs minutes to rule out the orders one by one.
std::string slow_task() {
  std::string t =
      "task t {\n  sampling 100 Hz;\n  level 0 m { label a duration exactly(1 s); }\n"
      "  transitions { initial : a 1; a -> a 0.5 | end 0.5; }\n  level 1 h { composite c {";
  for (int i = 0; i < 10; ++i) t += " s" + std::to_string(i) + ": a;";
  for (int i = 0; i < 10; ++i)
    for (int j = i + 1; j < 10; ++j) t += " s" + std::to_string(i) + " before | after s" + std::to_string(j) + ";";
  return t + " duration within [1 s, 9 s]; } }\n}\n";
}

// Decided at once: two sequential slots, no hull bound.
const char* const quick_task =
    "task t {\n  sampling 100 Hz;\n  level 0 m { label a, b duration exactly(1 s); }\n"
    "  transitions { initial : a 1; a -> b 1; b -> end 1; }\n"
    "  level 1 h { composite c { x: a; y: b; x before y; } }\n}\n";

struct session {
  std::mutex m;
  std::vector<json> sent;
  server s;
  explicit session(server_options o)
      : s([this](const json& msg) {
          std::lock_guard lock(m);
          sent.push_back(msg);
        },
          o) {
    s.handle({{"jsonrpc", "2.0"}, {"id", 1}, {"method", "initialize"}, {"params", json::object()}});
  }
  void open(const std::string& uri, int version, const std::string& text) {
    s.handle({{"jsonrpc", "2.0"},
              {"method", "textDocument/didOpen"},
              {"params", {{"textDocument", {{"uri", uri}, {"version", version}, {"text", text}}}}}});
  }
  void change(const std::string& uri, int version, const std::string& text) {
    s.handle({{"jsonrpc", "2.0"},
              {"method", "textDocument/didChange"},
              {"params",
               {{"textDocument", {{"uri", uri}, {"version", version}}},
                {"contentChanges", json::array({{{"text", text}}})}}}});
  }
  // The versions of every diagnostics publication for `uri`, in order.
  std::vector<int> versions(const std::string& uri) {
    std::lock_guard lock(m);
    std::vector<int> out;
    for (const auto& msg : sent)
      if (msg.value("method", "") == "textDocument/publishDiagnostics" && msg["params"]["uri"] == uri)
        out.push_back(msg["params"].value("version", -1));
    return out;
  }
};

server_options unlimited() {
  server_options o;
  o.budget.search_nodes = 0;  // only cancellation can end the slow search early
  return o;
}

// Runs `f` and requires it to return within `limit`, a liveness bound far above the time
// cancellation takes and far below the time the search takes without it. A call still running at
// the limit can neither be joined nor abandoned safely, so the test process ends there, failed.
template <class F>
void returns_within(std::chrono::seconds limit, const char* what, F f) {
  auto done = std::async(std::launch::async, f);
  if (done.wait_for(limit) != std::future_status::ready) {
    std::fprintf(stderr, "FAILED: %s (still running after %llds)\n", what,
                 static_cast<long long>(limit.count()));
    std::_Exit(1);
  }
  done.get();
}

TEST(cancel, a_newer_version_abandons_the_running_search) {
  session x(unlimited());
  x.open("file:///t.task", 1, slow_task());
  std::this_thread::sleep_for(200ms);  // the worker is searching version 1 by now
  x.change("file:///t.task", 2, quick_task);
  returns_within(60s, "the search of version 1 went on after version 2 arrived", [&] { x.s.wait_idle(); });
  // Version 1: its fast publication only; version 2: fast and consistency.
  EXPECT_EQ(x.versions("file:///t.task"), (std::vector<int>{1, 2, 2}));
  x.s.stop();
}

TEST(cancel, closing_the_document_abandons_its_search) {
  session x(unlimited());
  x.open("file:///t.task", 1, slow_task());
  std::this_thread::sleep_for(200ms);
  x.s.handle({{"jsonrpc", "2.0"},
              {"method", "textDocument/didClose"},
              {"params", {{"textDocument", {{"uri", "file:///t.task"}}}}}});
  returns_within(60s, "the search went on after its document closed", [&] { x.s.wait_idle(); });
  x.open("file:///u.task", 1, quick_task);  // the worker is free for the next document
  returns_within(60s, "the next document's pass", [&] { x.s.wait_idle(); });
  EXPECT_EQ(x.versions("file:///u.task"), (std::vector<int>{1, 1}));
  x.s.stop();
}

TEST(cancel, stopping_the_server_abandons_the_search) {
  session x(unlimited());
  x.open("file:///t.task", 1, slow_task());
  std::this_thread::sleep_for(200ms);
  returns_within(60s, "stop() waited for the search", [&] { x.s.stop(); });
  EXPECT_EQ(x.versions("file:///t.task"), (std::vector<int>{1}));
}

}  // namespace
}  // namespace maherp::lsp
