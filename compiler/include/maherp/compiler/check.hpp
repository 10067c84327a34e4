// The checker: resolves names and makes every check of the language spec, section 4.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <filesystem>

#include "maherp/compiler/model.hpp"
#include "maherp/grammar/ast.hpp"
#include "maherp/grammar/diagnostics.hpp"
#include "maherp/grammar/source.hpp"

namespace maherp::compiler {

// The work the consistency pass may spend on one composite. A composite whose verdict is not
// reached within it gets warning W0314 ("not decided") and is kept as written; an inconsistent
// one may then be explained by a set that is not minimal (said in a hint); hull bounds beyond
// the leaf budget are the closed network's sound outer bound instead of exact extremes.
struct consistency_budget {
  // Search nodes per consistency decision (one decision for the verdict, one more per
  // declaration when an inconsistency is explained); 0: unlimited.
  std::uint64_t search_nodes = 200000;
  // Atomic scenarios enumerated for a consistent composite's hull duration bounds.
  std::uint64_t hull_leaves = 20000;
};

struct check_options {
  // Folder that predictor paths are relative to (the task file's folder).
  std::filesystem::path task_dir = ".";
  // Run the composite consistency pass (Allen closure, search, metric durations).
  bool consistency = true;
  consistency_budget budget;
  // Set by another thread to abandon the consistency pass: its searches stop at their next node
  // and check() throws `cancelled` (no diagnostics are reported from an abandoned pass).
  const std::atomic<bool>* cancel = nullptr;
};

// Thrown by check() and parse_and_check() when check_options::cancel was set during the
// consistency pass.
struct cancelled : std::exception {
  const char* what() const noexcept override { return "the consistency pass was cancelled"; }
};

// Runs the passes in order; each appends diagnostics and keeps going. The model is complete
// enough to lower only when the sink has no errors.
model check(const grammar::ast::task& task, const grammar::source_file& src, grammar::diagnostic_sink& sink,
            const check_options& opts = {});

// Parses and checks one file: the front end in one call.
struct front_end_result {
  grammar::ast::file tree;
  std::optional<model> checked;  // absent when parsing failed
};
front_end_result parse_and_check(const grammar::source_file& src, grammar::diagnostic_sink& sink,
                                 const check_options& opts = {});

}  // namespace maherp::compiler
