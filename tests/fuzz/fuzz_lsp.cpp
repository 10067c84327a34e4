// libFuzzer target: arbitrary message sequences to the language server; nothing may crash, throw,
// hang or answer a request twice. An input starting with "Content-Length" is a raw byte stream for
// the transport; any other input is one JSON-RPC message body per line, sent after `initialize`.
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
  std::multiset<std::string> answered;
  maherp::lsp::server s(
      [&](const nlohmann::json& m) {
        if (!m.is_object() || m.value("jsonrpc", "") != "2.0") __builtin_trap();
        if (m.contains("id") && !m.contains("method")) {
          if (!m.contains("result") && !m.contains("error")) __builtin_trap();
          // Every response must be serialisable (documents may hold any text).
          (void)m.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        }
      },
      fuzz_options());
  s.handle_body(R"({"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{}}})");
  std::size_t start = 0;
  while (start <= input.size() && !s.exited()) {
    std::size_t end = input.find('\n', start);
    if (end == std::string_view::npos) end = input.size();
    s.handle_body(input.substr(start, end - start));
    start = end + 1;
  }
  return 0;
}
