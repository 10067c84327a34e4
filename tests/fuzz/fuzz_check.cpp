// libFuzzer target: parse and check arbitrary bytes as a task file; nothing may crash or throw.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "maherp/compiler/check.hpp"
#include "maherp/grammar/format.hpp"
#include "maherp/grammar/parser.hpp"

#include "fuzz_budget.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace g = maherp::grammar;
  g::source_manager sources;
  g::diagnostic_sink sink;
  const auto& src = sources.add("fuzz.task", std::string(reinterpret_cast<const char*>(data), size));
  maherp::compiler::check_options opts;
  opts.budget = maherp::fuzz::check_budget();
  auto r = maherp::compiler::parse_and_check(src, sink, opts);
  // Rendering must cope with every span the stages produce.
  {
    const auto diagnostics = sink.sorted();
    std::ostringstream os;
    g::render_text(os, sources, diagnostics);
    g::render_json(os, sources, diagnostics);
  }
  // A file without syntax errors formats to a file that parses to the same layout again.
  if (r.tree.root && !sink.has_errors()) {
    std::string once = g::format(r.tree, src);
    g::diagnostic_sink sink2;
    const auto& src2 = sources.add("once", once);
    auto tree2 = g::parse(src2, sink2);
    if (sink2.has_errors() || !tree2.root) __builtin_trap();
    if (g::format(tree2, src2) != once) __builtin_trap();
  }
  return 0;
}
