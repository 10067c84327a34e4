// `maherp check FILE...`: parse and check task files and print their diagnostics.
#include <fmt/format.h>

#include "args.hpp"
#include "commands.hpp"
#include "front_end.hpp"

namespace maherp::cli {
namespace {

constexpr const char* help = R"(usage: maherp check FILE... [--json] [--werror] [-q] [--max-nodes N]

Parses and checks task files and prints every problem found, with its location.

  --json         print the diagnostics as JSON on stdout instead of text on stderr
  --werror       treat warnings as errors
  -q             print errors only (no warnings, no summary)
  --max-nodes N  search nodes per consistency decision of a composite (default 200000; 0: no
                 limit); a composite not decided within them gets warning W0314

Exit status: 0 no errors, 1 some file has errors, 2 a file cannot be read or bad usage.
)";

int run_check(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h").flag("json").flag("werror").flag("quiet", "q").option("max-nodes");
  a.parse(argv);
  if (a.has("help")) {
    io.out << help;
    return exit_ok;
  }
  if (a.positional().empty()) throw usage_error{"no task files given"};
  diagnostics_options dopts{a.has("json"), a.has("werror"), a.has("quiet")};
  compiler::consistency_budget budget;
  if (auto n = a.unsigned_integer("max-nodes")) budget.search_nodes = *n;
  grammar::source_manager sources;
  grammar::diagnostic_sink sink;
  bool unreadable = false;
  struct summary {
    std::string path;
    std::size_t errors, warnings, labels, composites;
  };
  std::vector<summary> summaries;
  for (const auto& path : a.positional()) {
    std::size_t e0 = sink.errors(), w0 = sink.warnings();
    auto r = load_task(io, path, sources, sink, true, budget);
    if (!r) {
      unreadable = true;
      continue;
    }
    std::size_t labels = 0, composites = 0;
    if (r->checked) {
      composites = r->checked->composites.size();
      labels = r->checked->labels.size() - composites;
    }
    summaries.push_back({path, sink.errors() - e0, sink.warnings() - w0, labels, composites});
  }
  print_diagnostics(io, sources, sink, dopts);
  if (!dopts.json && !dopts.quiet) {
    for (const auto& s : summaries) {
      std::size_t errors = s.errors + (dopts.werror ? s.warnings : 0);
      std::size_t warnings = dopts.werror ? 0 : s.warnings;
      if (errors == 0) {
        io.out << fmt::format("{}: ok ({} label{}, {} composite{}{})\n", s.path, s.labels, s.labels == 1 ? "" : "s",
                              s.composites, s.composites == 1 ? "" : "s",
                              warnings ? fmt::format(", {} warning{}", warnings, warnings == 1 ? "" : "s") : "");
      } else {
        io.out << fmt::format("{}: {} error{}{}\n", s.path, errors, errors == 1 ? "" : "s",
                              warnings ? fmt::format(", {} warning{}", warnings, warnings == 1 ? "" : "s") : "");
      }
    }
  }
  if (unreadable) return exit_usage;
  return sink.has_errors() ? exit_input_errors : exit_ok;
}

const registrar reg{{"check", "parse and check task files; print diagnostics", &run_check}};

}  // namespace
}  // namespace maherp::cli
