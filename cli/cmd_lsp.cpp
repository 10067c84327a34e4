// `maherp lsp`: the language server for .task files on stdin/stdout.
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/lsp/server.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help = R"(usage: maherp lsp [--stdio] [--max-nodes N] [--no-consistency]

Serves the Language Server Protocol for .task files on stdin and stdout (JSON-RPC with
Content-Length framing, full document sync): diagnostics as `maherp check` reports them, hover,
definition, references, rename, outline, folding, completion, formatting, semantic tokens.
The composite consistency pass runs after the fast checks on a worker thread; a newer
version of the document, closing it, or shutdown cancels a pass that is still running.

  --stdio           accepted for editors that pass it (stdio is the only transport)
  --max-nodes N     search nodes per consistency decision (default 200000; 0: no limit)
  --no-consistency  publish the fast checks only

Exit status: 0 after shutdown and exit or at the end of stdin, 1 on exit without shutdown.
)";

int run_lsp(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("stdio").flag("no-consistency").option("max-nodes");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (!a.positional().empty()) throw usage_error{"lsp takes no file arguments"};
  lsp::server_options opts;
  opts.consistency = !a.has("no-consistency");
  if (auto n = a.unsigned_integer("max-nodes")) opts.budget.search_nodes = *n;
  return lsp::run_stdio(std::cin, io.out, opts);
}

const registrar reg{{"lsp", "language server for editors (LSP over stdio)", &run_lsp}};

}  // namespace
}  // namespace maherp::cli
