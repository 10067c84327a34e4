// A bundled task (tasks/NAME.task) compiled to tables for benchmarks; empty tables when it does
// not compile (the benchmark then reports an error).
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include "maherp/compiler/check.hpp"
#include "maherp/compiler/lower.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::bench {

inline runtime::tables compile_bundled_task(const std::string& name) {
  const std::string path = std::string(MAHERP_SOURCE_DIR) + "/tasks/" + name + ".task";
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  grammar::source_manager sources;
  grammar::diagnostic_sink sink;
  const auto& src = sources.add(path, ss.str());
  auto fe = compiler::parse_and_check(src, sink, {});
  if (!fe.checked || sink.has_errors()) return {};
  auto t = compiler::lower(*fe.checked, {path, src.text()}, sink);
  return t ? *t : runtime::tables{};
}

}  // namespace maherp::bench
