// Reading task files and running the front end for the subcommands that take .task files.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "maherp/compiler/check.hpp"
#include "maherp/grammar/diagnostics.hpp"
#include "maherp/grammar/source.hpp"

namespace maherp::cli {

struct diagnostics_options {
  bool json = false;
  bool werror = false;
  bool quiet = false;
};

// Prints the sink's diagnostics (text on stderr, or JSON on stdout) after applying --werror.
void print_diagnostics(io& io, const grammar::source_manager& sources, grammar::diagnostic_sink& sink,
                       const diagnostics_options& opts);

// Parses and checks one task file. Returns nullopt when the file cannot be read (message printed).
std::optional<compiler::front_end_result> load_task(io& io, const std::string& path, grammar::source_manager& sources,
                                                    grammar::diagnostic_sink& sink, bool consistency = true,
                                                    const compiler::consistency_budget& budget = {});

}  // namespace maherp::cli
