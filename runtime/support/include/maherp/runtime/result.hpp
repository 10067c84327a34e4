// The one result type of every reader and encoder of maherp: a value, or every problem found with
// its location, and one formatter that turns a problem into the line a user reads.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace maherp::runtime {

// One problem with an input: where and why. A problem in a JSON document has a `location` (a JSON
// pointer such as "/labels/3/duration/pmf/0"); a problem in a text file (CSV) has a 1-based `line`
// and byte `column`; a problem with the whole input (it cannot be read, it is not JSON) has
// neither. `reason` is a sentence that says what is wrong.
struct problem {
  std::string location;
  std::string reason;
  int line = 0;    // 0: not tied to a line
  int column = 0;  // 0: the whole line (or no line)

  // The problem without its file: "at /labels/3: reason", "3:7: reason", "3: reason" or "reason".
  std::string message() const;
  friend bool operator==(const problem&, const problem&) = default;
};

// The problem as a user reads it, after the input's name: "PATH: at /labels/3: reason",
// "PATH:3:7: reason" (compiler style, so editors jump to it), "PATH:3: reason" or "PATH: reason".
std::string format_problem(std::string_view path, const problem& p);

// The messages of the problems (problem::message), one per line, no final newline.
std::string messages_of(const std::vector<problem>& problems);

// A value, or why there is none. `value` is set exactly when `problems` is empty; a reader that
// collects problems reports every one it finds (up to its cap), in the order of the input.
// `io_error` says that the input could not be read at all (then `problems` holds one entry saying
// why), which the command line reports with another exit status than a malformed input.
template <class T>
struct result {
  std::optional<T> value;
  std::vector<problem> problems;
  bool io_error = false;

  static result ok(T v) { return result{std::move(v), {}, false}; }
  static result fail(problem p, bool io = false) {
    return result{std::nullopt, {std::move(p)}, io};
  }
  static result fail(std::string reason, bool io = false) {
    return fail(problem{{}, std::move(reason)}, io);
  }
  static result fail(std::vector<problem> ps, bool io = false) {
    return result{std::nullopt, std::move(ps), io};
  }
  // The same problems for a value of another type (a reader passing on what a reader below it
  // found).
  template <class U>
  static result fail(const result<U>& other) {
    return result{std::nullopt, other.problems, other.io_error};
  }

  explicit operator bool() const { return value.has_value(); }
  bool ok() const { return value.has_value(); }
  T& operator*() { return *value; }
  const T& operator*() const { return *value; }
  T* operator->() { return &*value; }
  const T* operator->() const { return &*value; }
  // Every problem's message (problem::message), one per line; "" when there is none.
  std::string error() const { return messages_of(problems); }
};

}  // namespace maherp::runtime
