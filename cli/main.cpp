// The maherp command line: dispatches to the registered subcommands and maps failures to exit codes.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/version.hpp"

namespace maherp::cli {
namespace {

std::vector<command>& registry() {
  static std::vector<command> commands;
  return commands;
}

void print_usage(std::ostream& os) {
  os << "usage: maherp <command> [options]\n\ncommands:\n";
  auto commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const command& a, const command& b) { return a.name < b.name; });
  for (const auto& c : commands) {
    os << "  " << c.name << std::string(c.name.size() < 10 ? 10 - c.name.size() : 1, ' ')
       << c.summary << "\n";
  }
  os << "\nRun 'maherp <command> --help' for a command's options.\n";
}

}  // namespace

registrar::registrar(command c) { registry().push_back(c); }

}  // namespace maherp::cli

int main(int argc, char** argv) {
  using namespace maherp::cli;
  std::ios::sync_with_stdio(false);
  io streams{std::cout, std::cerr, isatty(STDOUT_FILENO) == 1, isatty(STDERR_FILENO) == 1};
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_usage(std::cerr);
    return exit_usage;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage(std::cout);
    return exit_ok;
  }
  if (args[0] == "--version") {
    std::cout << "maherp " << maherp::version << "\n";
    return exit_ok;
  }
  const auto& commands = registry();
  auto it = std::find_if(commands.begin(), commands.end(),
                         [&](const command& c) { return c.name == args[0]; });
  if (it == commands.end()) {
    std::cerr << "maherp: unknown command '" << args[0] << "'\n\n";
    print_usage(std::cerr);
    return exit_usage;
  }
  try {
    int rc = it->run(std::span<const std::string_view>(args).subspan(1), streams);
    std::cout.flush();
    return rc;
  } catch (const usage_error& e) {
    std::cerr << "maherp " << it->name << ": " << e.message << "\n"
              << "Run 'maherp " << it->name << " --help' for usage.\n";
    return exit_usage;
  } catch (const std::exception& e) {
    std::cerr << "maherp " << it->name << ": internal error: " << e.what()
              << "\nThis is a bug in maherp; please report it with the input that caused it.\n";
    return exit_internal;
  } catch (...) {
    std::cerr << "maherp " << it->name << ": internal error (unknown exception)\n";
    return exit_internal;
  }
}
