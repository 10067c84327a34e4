// `maherp fmt FILE [--check] [-i]`: print a task file in canonical layout.
#include "args.hpp"
#include "commands.hpp"
#include "front_end.hpp"
#include "maherp/grammar/format.hpp"
#include "maherp/grammar/parser.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/read_file.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help = R"(usage: maherp fmt FILE... [--check] [-i]

Prints each task file in canonical layout on stdout. Comments are kept; formatting a formatted
file changes nothing. A file with syntax errors is not formatted (its errors are printed).

  --check    print nothing; exit 1 when some file is not in canonical layout (its name goes to stderr)
  -i         rewrite the files in place (atomically)
)";

int run_fmt(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("check").flag("in-place", "i");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().empty()) throw usage_error{"no task files given"};
  if (a.has("check") && a.has("in-place")) throw usage_error{"--check and -i cannot be combined"};
  int rc = exit_ok;
  for (const auto& path : a.positional()) {
    auto file = runtime::read_file(path);
    if (!file) {
      io.err << "maherp: " << file.error() << "\n";
      rc = exit_usage;
      continue;
    }
    grammar::source_manager sources;
    grammar::diagnostic_sink sink;
    const auto& src = sources.add(path, std::move(*file));
    auto tree = grammar::parse(src, sink);
    if (sink.has_errors() || !tree.root) {
      print_diagnostics(io, sources, sink, {});
      io.err << "maherp fmt: '" << path << "' has syntax errors; not formatted\n";
      if (rc == exit_ok) rc = exit_input_errors;
      continue;
    }
    std::string formatted = grammar::format(tree, src);
    if (a.has("check")) {
      if (formatted != src.text()) {
        io.err << path << ": not formatted\n";
        if (rc == exit_ok) rc = exit_input_errors;
      }
    } else if (a.has("in-place")) {
      if (formatted != src.text()) {
        if (auto err = runtime::write_file_atomically(path, formatted)) {
          io.err << "maherp: " << *err << "\n";
          rc = exit_usage;
        }
      }
    } else {
      io.out << formatted;
    }
  }
  return rc;
}

const registrar reg{{"fmt", "print task files in canonical layout (--check, -i)", &run_fmt}};

}  // namespace
}  // namespace maherp::cli
