// libFuzzer target: arbitrary message sequences to the language server; nothing may crash, throw,
// hang or answer a request twice. An input starting with "Content-Length" is a raw byte stream for
// the transport; any other input is one JSON-RPC message body per line, sent after `initialize`:
// every message gets at most one response, a request (a method and an integer or string id)
// exactly one, carrying its id, and a notification (a method, no id) none.
#include <cstddef>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include "maherp/lsp/server.hpp"
#include "maherp/lsp/transport.hpp"

#include "fuzz_budget.hpp"

namespace {

maherp::lsp::server_options fuzz_options() {
  maherp::lsp::server_options o;
  // Inline and small: the search itself is fuzzed by fuzz_allen; here every input would pay for it.
  o.async_consistency = false;
  o.budget = maherp::fuzz::check_budget();
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  if (input.rfind("Content-Length", 0) == 0) {
    std::istringstream in{std::string(input)};
    std::ostringstream out;
    maherp::lsp::run_stdio(in, out, fuzz_options());
    // Whatever came in, what goes out is framed messages that the transport reads back.
    std::istringstream back(out.str());
    std::string body, error;
    for (;;) {
      auto st = maherp::lsp::read_message(back, body, error);
      if (st == maherp::lsp::read_status::eof) break;
      if (st != maherp::lsp::read_status::message) __builtin_trap();
    }
    return 0;
  }
  // The ids of the responses to the message being handled (the server handles one at a time and
  // answers inline; only notifications come from elsewhere).
  std::multiset<std::string> answered;
  maherp::lsp::server s(
      [&](const nlohmann::json& m) {
        if (!m.is_object() || m.value("jsonrpc", "") != "2.0") __builtin_trap();
        if (m.contains("id") && !m.contains("method")) {
          if (!m.contains("result") && !m.contains("error")) __builtin_trap();
          // Every response must be serialisable (documents may hold any text).
          (void)m.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
          answered.insert(m["id"].dump());
        }
      },
      fuzz_options());
  // Sends one body and checks the responses it got against what JSON-RPC asks of them.
  auto send = [&](std::string_view body) {
    answered.clear();
    s.handle_body(body);
    if (answered.size() > 1) __builtin_trap();
    const auto m = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
    if (m.is_discarded() || !m.is_object() || !m.contains("method") || !m["method"].is_string())
      return;
    if (!m.contains("id")) {
      if (!answered.empty()) __builtin_trap();  // notifications are never answered
      return;
    }
    const auto& id = m["id"];
    // `exit` sent as a request ends the server without an answer.
    if (!(id.is_number_integer() || id.is_string()) || s.exited()) return;
    if (answered.size() != 1 || *answered.begin() != id.dump()) __builtin_trap();
  };
  send(R"({"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{}}})");
  std::size_t start = 0;
  while (start <= input.size() && !s.exited()) {
    std::size_t end = input.find('\n', start);
    if (end == std::string_view::npos) end = input.size();
    send(input.substr(start, end - start));
    start = end + 1;
  }
  return 0;
}
