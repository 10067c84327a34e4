// `maherp convert TABLES -o OUT [--format json|binary]`: rewrite tables in either encoding.
#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_encoding.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help = R"(usage: maherp convert TABLES -o OUT [--format json|binary] [-q]

Reads runtime tables in either encoding (JSON, or binary: recognised by its first bytes),
checks them as every loader does, and writes them in the encoding asked for. Converting to
binary and back gives the same JSON bytes. The output is written atomically.

  -o, --output FILE  where to write the tables (required)
  --format F         json (default) or binary
  -q                 print nothing on success

Exit status: 0 written, 1 the tables are invalid, 2 bad usage or a file cannot be read or written.
)";

int run_convert(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("quiet", "q").output_option().option("format");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().size() != 1) throw usage_error{"convert takes exactly one tables file"};
  auto output = a.output();
  if (!output || output->empty()) throw usage_error{"convert needs an output file: -o OUT"};
  const std::string format_name = a.value("format").value_or("json");
  const auto format = runtime::parse_tables_encoding(format_name);
  if (!format)
    throw usage_error{
        fmt::format("--format '{}': it must be {}", format_name, runtime::tables_encoding_choices)};

  const std::string& path = a.positional().front();
  auto loaded = runtime::load_tables_file(path);
  if (!loaded) return report_problems(io, path, loaded);
  const std::string bytes = runtime::encode_tables(*loaded.value, *format);
  if (auto err = runtime::write_file_atomically(*output, bytes)) {
    io.err << "maherp: " << *err << "\n";
    return exit_usage;
  }
  if (!a.has("quiet")) {
    io.out << fmt::format("{}: wrote {} ({}, {} bytes)\n", path, *output, format_name,
                          bytes.size());
  }
  return exit_ok;
}

const registrar reg{
    {"convert", "rewrite runtime tables as JSON or in the binary encoding", &run_convert}};

}  // namespace
}  // namespace maherp::cli
