// The editor features over one analysed document, as protocol JSON (LSP 3.17 shapes).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "maherp/lsp/analysis.hpp"

namespace maherp::lsp {

// JSON-RPC error codes used here.
enum error_code : int {
  parse_error = -32700,
  invalid_request = -32600,
  method_not_found = -32601,
  invalid_params = -32602,
  internal_error = -32603,
  server_not_initialized = -32002,
  request_failed = -32803,
};

// A request that cannot be served as asked: answered with this code and message.
struct request_error : std::runtime_error {
  int code;
  request_error(int c, const std::string& message) : std::runtime_error(message), code(c) {}
};

nlohmann::json to_json(const position& p);
nlohmann::json range_of(const document_analysis& a, grammar::span s);

// publishDiagnostics params: the same codes, messages and ranges as `maherp check`, every note as
// related information (a note without a location points at its diagnostic).
nlohmann::json diagnostics_params(const document_analysis& a);

// `full` is the consistency analysis of the same version, when there is one (for composites'
// propagated relations); null results where nothing is under the cursor.
nlohmann::json hover(const document_analysis& a, const document_analysis* full,
                     std::uint32_t offset);
nlohmann::json definition(const document_analysis& a, std::uint32_t offset);
nlohmann::json references(const document_analysis& a, std::uint32_t offset,
                          bool include_declaration);
nlohmann::json prepare_rename(const document_analysis& a, std::uint32_t offset);
// Throws request_error for a name that is not a label or a new name that cannot name one.
nlohmann::json rename(const document_analysis& a, std::uint32_t offset,
                      const std::string& new_name);
nlohmann::json document_symbols(const document_analysis& a);
nlohmann::json folding_ranges(const document_analysis& a);
nlohmann::json completion(const document_analysis& a, std::uint32_t offset);
// One edit replacing the whole text with the `fmt` layout; [] when it is already formatted or has
// syntax errors (a file with syntax errors is not formatted).
nlohmann::json formatting(const document_analysis& a);
nlohmann::json semantic_tokens(const document_analysis& a);

// The legend announced in `initialize` (semanticTokens's data indexes it).
nlohmann::json semantic_tokens_legend();

}  // namespace maherp::lsp
