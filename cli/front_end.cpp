// Reading task files, running parse and check, and printing diagnostics for the CLI.
#include "front_end.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace maherp::cli {

std::optional<std::string> read_file(const std::string& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "'" + path + "' is a directory, not a file";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read '" + path + "': " + std::strerror(errno);
    return std::nullopt;
  }
  auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_input_bytes) {
    error = "'" + path + "' is too large (" + std::to_string(size >> 20) + " MiB; the limit is 256 MiB)";
    return std::nullopt;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    error = "cannot read '" + path + "'";
    return std::nullopt;
  }
  std::string text = std::move(ss).str();
  if (text.size() > max_input_bytes) {
    error = "'" + path + "' is too large (the limit is 256 MiB)";
    return std::nullopt;
  }
  return text;
}

void print_diagnostics(io& io, const grammar::source_manager& sources, grammar::diagnostic_sink& sink,
                       const diagnostics_options& opts) {
  if (opts.werror) sink.promote_warnings();
  grammar::render_options ro;
  ro.errors_only = opts.quiet;
  auto ds = sink.sorted();
  if (opts.json) {
    grammar::render_json(io.out, sources, ds, ro);
  } else {
    grammar::render_text(io.err, sources, ds, ro);
    if (sink.suppressed() > 0) {
      io.err << "maherp: " << sink.suppressed() << " more errors not shown\n";
    }
  }
}

std::optional<compiler::front_end_result> load_task(io& io, const std::string& path, grammar::source_manager& sources,
                                                    grammar::diagnostic_sink& sink, bool consistency,
                                                    const compiler::consistency_budget& budget) {
  std::string error;
  auto text = read_file(path, error);
  if (!text) {
    io.err << "maherp: " << error << "\n";
    return std::nullopt;
  }
  const auto& src = sources.add(path, std::move(*text));
  compiler::check_options opts;
  opts.task_dir = std::filesystem::path(path).parent_path();
  if (opts.task_dir.empty()) opts.task_dir = ".";
  opts.consistency = consistency;
  opts.budget = budget;
  return compiler::parse_and_check(src, sink, opts);
}

}  // namespace maherp::cli
