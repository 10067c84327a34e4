// The maherp subcommands: each lives in its own cmd_<name>.cpp and registers itself at start-up.
#pragma once

#include <ostream>
#include <span>
#include <string_view>
#include <vector>

#include "maherp/runtime/result.hpp"

namespace maherp::cli {

// Exit codes of the interfaces spec.
enum exit_code : int { exit_ok = 0, exit_input_errors = 1, exit_usage = 2, exit_internal = 3 };

struct io {
  std::ostream& out;
  std::ostream& err;
  bool out_is_tty = false;
  bool err_is_tty = false;
};

// A subcommand receives the arguments after its name. It throws usage_error for bad usage;
// any other exception escaping it is a bug and is reported with exit code 3.
using command_fn = int (*)(std::span<const std::string_view> args, io& io);

struct command {
  std::string_view name;
  std::string_view summary;
  command_fn run;
};

// The one way the subcommands show what a reader found wrong: every problem on stderr as
// "maherp: " + runtime::format_problem(path, p). Returns the exit status: exit_usage when the
// input could not be read at all, exit_input_errors when it is malformed.
int report_problems(io& io, std::string_view path, const std::vector<runtime::problem>& problems,
                    bool io_error);
template <class T>
int report_problems(io& io, std::string_view path, const runtime::result<T>& r) {
  return report_problems(io, path, r.problems, r.io_error);
}

}  // namespace maherp::cli

namespace maherp::cli {

// Each cmd_<name>.cpp registers its command at start-up with a static `registrar`.
struct registrar {
  explicit registrar(command c);
};

}  // namespace maherp::cli
