// A small command-line argument reader shared by the maherp subcommands, with typed getters so
// that every command parses numbers, times and lists the same way and words errors alike.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace maherp::cli {

// Raised for bad usage (unknown flag, missing value): the driver prints it and exits with 2.
struct usage_error {
  std::string message;
};

// Declares the flags a command accepts, then reads argv against them.
// Flags are "--name", "--name=value", "--name value" or a short alias like "-o value".
//
// The output file or directory of every command is the option "output", written -o or --output:
// declare it with output_option(). Commands that had another name for it keep that name as a
// long alias (alias("out", "output") in `simulate`).
class args {
 public:
  // A switch takes no value; an option takes one. Short aliases ("-o") map to the long name.
  args& flag(std::string name, std::string short_alias = {});
  args& option(std::string name, std::string short_alias = {});
  // Another long name ("--out") for a declared flag or option ("output").
  args& alias(std::string long_alias, std::string name);
  // option("output", "o"): the one name of the output option.
  args& output_option() { return option("output", "o"); }

  // Reads the arguments; throws usage_error on an unknown flag or a missing value.
  void parse(std::span<const std::string_view> argv);

  bool has(std::string_view name) const;
  std::optional<std::string> value(std::string_view name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // The value of -o/--output (or of an alias of it).
  std::optional<std::string> output() const { return value("output"); }

  // Typed getters. Each gives nullopt when the option was not given, and throws usage_error when
  // its value is malformed, always worded "--NAME: must be <what>, not 'VALUE'":
  //   integer("per-label", 1, 1000)  "--per-label: must be a whole number in 1..1000, not 'x'"
  //   number("degree", 0, 1e6)        "--degree: must be a number in 0..1e+06, not 'nan'"
  //   seconds("from")                 "--from: must be a time (12.5, 12.5s, 250ms, 2min), not '3h'"
  //   list("labels")                  "--labels: must be a comma-separated list, not ','"

  // A whole number written in decimal ("12", "-3"; not "1e3", "0x10", "1.0") in [lo, hi].
  std::optional<std::int64_t> integer(std::string_view name, std::int64_t lo,
                                      std::int64_t hi) const;
  // A whole number in 0..2^64 - 1 (seeds).
  std::optional<std::uint64_t> unsigned_integer(std::string_view name) const;
  // A finite decimal number ("0.5", "1e-3", "-2") in [lo, hi].
  std::optional<double> number(std::string_view name, double lo, double hi) const;
  // A time in seconds, finite and >= 0: a number with no unit or the unit s, ms or min.
  std::optional<double> seconds(std::string_view name) const;
  // Comma-separated items, none empty ("a,b,c"; not "a,,b" nor "").
  std::optional<std::vector<std::string>> list(std::string_view name) const;
  // Comma-separated whole numbers, each in [lo, hi].
  std::optional<std::vector<std::int64_t>> integer_list(std::string_view name, std::int64_t lo,
                                                        std::int64_t hi) const;
  // Exactly `count` comma-separated finite numbers ("0.2,-0.3,0.15" for count 3).
  std::optional<std::vector<double>> number_list(std::string_view name, std::size_t count) const;

 private:
  [[noreturn]] void bad_value(std::string_view name, std::string_view what,
                              const std::string& value) const;

  std::set<std::string, std::less<>> flags_, options_;
  std::map<std::string, std::string, std::less<>> aliases_;       // short alias -> name
  std::map<std::string, std::string, std::less<>> long_aliases_;  // long alias -> name
  std::set<std::string, std::less<>> seen_flags_;
  std::map<std::string, std::string, std::less<>> values_;
  std::vector<std::string> positional_;
};

// The same parsers on a bare string, for values that are not an option's (one item of a list):
// nullopt when malformed.
std::optional<std::int64_t> parse_integer(std::string_view text);
std::optional<double> parse_number(std::string_view text);
std::optional<double> parse_seconds(std::string_view text);

}  // namespace maherp::cli
