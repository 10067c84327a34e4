// Reading task files, running parse and check, and printing diagnostics for the CLI.
#include "front_end.hpp"

#include <filesystem>

#include "maherp/runtime/read_file.hpp"

namespace maherp::cli {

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
  // Spans are 32-bit byte offsets: read_file's 256 MiB limit keeps every offset in range.
  auto file = runtime::read_file(path);
  if (!file) {
    io.err << "maherp: " << file.error() << "\n";
    return std::nullopt;
  }
  const auto& src = sources.add(path, std::move(*file));
  compiler::check_options opts;
  opts.task_dir = std::filesystem::path(path).parent_path();
  if (opts.task_dir.empty()) opts.task_dir = ".";
  opts.consistency = consistency;
  opts.budget = budget;
  return compiler::parse_and_check(src, sink, opts);
}

int report_problems(io& io, std::string_view path, const std::vector<runtime::problem>& problems,
                    bool io_error) {
  for (const auto& p : problems) io.err << "maherp: " << runtime::format_problem(path, p) << "\n";
  return io_error ? exit_usage : exit_input_errors;
}

}  // namespace maherp::cli
