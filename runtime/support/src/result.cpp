// Formatting problems the one way every reader and the command line show them.
#include "maherp/runtime/result.hpp"

#include <fmt/format.h>

namespace maherp::runtime {

std::string problem::message() const {
  if (line > 0 && column > 0) return fmt::format("{}:{}: {}", line, column, reason);
  if (line > 0) return fmt::format("{}: {}", line, reason);
  if (!location.empty()) return fmt::format("at {}: {}", location, reason);
  return reason;
}

std::string format_problem(std::string_view path, const problem& p) {
  // A line and column follow the path directly (PATH:3:7:), as compilers print them.
  if (p.line > 0) return fmt::format("{}:{}", path, p.message());
  return fmt::format("{}: {}", path, p.message());
}

std::string messages_of(const std::vector<problem>& problems) {
  std::string out;
  for (const auto& p : problems) {
    if (!out.empty()) out += '\n';
    out += p.message();
  }
  return out;
}

}  // namespace maherp::runtime
