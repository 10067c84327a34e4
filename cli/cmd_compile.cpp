// `maherp compile FILE -o TABLES [--format json|binary]`: check a task, then lower it to runtime
// tables.
#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "front_end.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_encoding.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help =
    R"(usage: maherp compile FILE -o TABLES [--format json|binary] [--json] [--werror] [-q]

Checks a task file and, when it has no errors, writes its runtime tables (maherp.tables,
version 1; see docs/tables.md). The output is written atomically: on any error nothing is
written and an existing file is left as it was.

  -o, --output FILE  where to write the tables (required)
  --format F         json (default): the documented JSON form; binary: the same tables in the
                     binary encoding, which loads much faster (every reader accepts both)
  --json             print the diagnostics as JSON on stdout instead of text on stderr
  --werror           treat warnings as errors
  -q                 print errors only

Exit status: 0 written, 1 the task has errors, 2 bad usage or a file cannot be read or written.
)";

int run_compile(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h")
      .flag("json")
      .flag("werror")
      .flag("quiet", "q")
      .output_option()
      .option("format");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"compile takes exactly one task file"};
  auto output = a.output();
  if (!output || output->empty()) throw usage_error{"compile needs an output file: -o TABLES.json"};
  const std::string format_name = a.value("format").value_or("json");
  const auto format = runtime::parse_tables_encoding(format_name);
  if (!format)
    throw usage_error{
        fmt::format("--format '{}': it must be {}", format_name, runtime::tables_encoding_choices)};
  const std::string& path = a.positional().front();
  diagnostics_options dopts{a.has("json"), a.has("werror"), a.has("quiet")};

  grammar::source_manager sources;
  grammar::diagnostic_sink sink;
  auto r = load_task(io, path, sources, sink);
  if (!r) return exit_usage;
  std::optional<runtime::tables> tables;
  if (r->checked && !sink.has_errors()) {
    compiler::lower_options lo{path,
                               sources.get(static_cast<std::uint32_t>(sources.size() - 1)).text()};
    tables = compiler::lower(*r->checked, lo, sink);
  }
  print_diagnostics(io, sources, sink, dopts);
  if (sink.has_errors() || !tables) return exit_input_errors;
  const std::string bytes = runtime::encode_tables(*tables, *format);
  if (auto err = runtime::write_file_atomically(*output, bytes)) {
    io.err << "maherp: " << *err << "\n";
    return exit_usage;
  }
  if (!dopts.json && !dopts.quiet) {
    io.out << fmt::format("{}: wrote {} ({} labels, {} composites, {} streams)\n", path, *output,
                          tables->labels.size() - tables->composites.size(),
                          tables->composites.size(), tables->streams.size());
  }
  return exit_ok;
}

const registrar reg{
    {"compile", "check a task file, then lower it to runtime tables", &run_compile}};

}  // namespace
}  // namespace maherp::cli
