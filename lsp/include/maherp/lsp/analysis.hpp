// One version of a document run through the front end: its tree, checked model, diagnostics, and
// every name occurrence (definitions and references) that the editor features look up.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "maherp/compiler/check.hpp"
#include "maherp/grammar/ast.hpp"
#include "maherp/grammar/diagnostics.hpp"
#include "maherp/grammar/source.hpp"
#include "maherp/lsp/text.hpp"

namespace maherp::lsp {

enum class symbol_kind { task, stream, relation_set, level, label, composite, slot };

// A name in the text. `key` identifies the thing named: "label:NAME" for labels and composites
// (a composite is a label of its level), "slot:COMPOSITE:NAME" for a composite's slots,
// "stream:NAME", "relation:NAME" (a named relation set), "level:NAME", "task:NAME".
struct occurrence {
  symbol_kind kind = symbol_kind::label;
  std::string key;
  std::string name;
  grammar::span where;
  bool definition = false;
};

struct analysis_options {
  std::string task_dir = ".";  // predictor paths are relative to it
  bool consistency = false;    // run the composite consistency pass
  compiler::consistency_budget budget;
  // Abandons the consistency pass once set (analyse then throws compiler::cancelled).
  const std::atomic<bool>* cancel = nullptr;
};

struct document_analysis {
  std::string uri;
  std::int64_t version = 0;
  bool consistency = false;  // the consistency pass was asked for
  grammar::source_manager sources;
  const grammar::source_file* src = nullptr;
  line_index lines;
  grammar::ast::file tree;
  std::optional<compiler::model> checked;        // absent when parsing failed
  std::vector<grammar::diagnostic> diagnostics;  // sorted as `maherp check` prints them
  std::size_t suppressed = 0;
  std::vector<occurrence> occurrences;  // in text order

  document_analysis() = default;
  document_analysis(const document_analysis&) = delete;
  document_analysis& operator=(const document_analysis&) = delete;

  const std::string& text() const { return src->text(); }
  // The occurrence whose name covers byte `offset` (its end included, so that a cursor right
  // after a name finds it).
  const occurrence* at(std::uint32_t offset) const;
  std::vector<const occurrence*> with_key(const std::string& key) const;
  const occurrence* definition_of(const std::string& key) const;
};

// Parses and checks `text` as `maherp check` does (with or without the consistency pass).
std::shared_ptr<const document_analysis> analyse(std::string uri, std::int64_t version,
                                                 std::string text, const analysis_options& opts);

// Whether the document's fast checks leave work for the consistency pass (no errors, and some
// composite to decide).
bool needs_consistency(const document_analysis& a);

}  // namespace maherp::lsp
