// The one internal JSON reader of maherp: parsing with duplicate keys and syntax errors located,
// typed getters that check each value, and a sink that collects every problem at its JSON pointer.
//
// Internal (detail/): it exposes nlohmann::json, which the public runtime headers keep out of
// their consumers' way. Readers of maherp files (tables, intervals, data-set manifests, model
// metadata, evidence) include it from their sources.
//
// How a reader uses it:
//   problem_sink sink;
//   auto root = parse_json(text, sink);           // syntax error or duplicate key -> sink
//   if (!root) return ...;
//   json_object doc(*root, "", sink, {"format", "version", "dt"});  // unknown keys -> sink
//   auto dt = doc.number("dt");                   // missing / not a finite number -> sink
//   if (!sink.empty()) return ...;                // every problem, each with its location
//
// Messages: "missing required field 'dt'" (located at the object), "must be a number, not a
// string", "5 is above 3", "must be an array of tracks, not an object", "unknown field 'x'
// (known here: a, b)", "duplicate key 'end'", "not valid JSON at line 3, column 7: ...".
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/result.hpp"

namespace maherp::runtime::detail {

using json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Locations: JSON pointers (RFC 6901). "" is the whole document, "/tracks/0/name" a member.

// One reference token: '~' is written "~0" and '/' is written "~1" (in that order of escaping,
// so "a/~b" becomes "a~1~0b").
std::string pointer_token(std::string_view key);
// The pointer of member `key` / element `index` of the value at `at`.
std::string pointer_child(std::string_view at, std::string_view key);
std::string pointer_child(std::string_view at, std::size_t index);

// ---------------------------------------------------------------------------------------------
// Problems

// Problems are runtime::problem with a JSON pointer as location (empty for the whole document or
// the file) and a reason of one sentence with no location in it.

// How many problems a reader reports before it stops (then one last problem says so).
inline constexpr std::size_t json_max_problems = 50;

// Collects problems up to a cap; past it, records one last "too many problems" entry (location
// empty) and drops the rest.
class problem_sink {
 public:
  explicit problem_sink(std::size_t max_problems = json_max_problems) : max_(max_problems) {}

  void add(std::string location, std::string reason);
  // A problem that leaves every value readable (an unknown field, a duplicate key): rules about
  // the values can still run after it without reporting noise.
  void add_soft(std::string location, std::string reason);

  bool empty() const { return problems_.empty(); }
  std::size_t size() const { return problems_.size(); }
  bool full() const { return truncated_; }
  // No problem so far other than soft ones: every value was read with its type.
  bool values_sound() const { return problems_.size() == soft_ && !truncated_; }
  const std::vector<problem>& problems() const { return problems_; }
  std::vector<problem> take() { return std::move(problems_); }

 private:
  std::size_t max_;
  std::vector<problem> problems_;
  std::size_t soft_ = 0;
  bool truncated_ = false;
};

// ---------------------------------------------------------------------------------------------
// Parsing

// Parses JSON text. A syntax error adds one problem (location empty) "not valid JSON at line L,
// column C: <why>" (1-based; columns count bytes) and gives nullopt. A key given twice in one
// object, at any depth, adds a soft problem "duplicate key 'k'" located at the second occurrence;
// the value is still returned (holding the last occurrence). Never throws.
std::optional<json> parse_json(std::string_view text, problem_sink& sink);

// "line L, column C" of a byte offset in `text` (1-based; columns count bytes).
std::string line_column(std::string_view text, std::size_t byte);

// ---------------------------------------------------------------------------------------------
// Values

// The type of a value as a message says it: "null", "a boolean", "an integer", "a number",
// "a string", "an array", "an object".
std::string type_phrase(const json& v);
// A value as it appears in a message: compact, one line, at most 40 characters.
std::string show_value(const json& v);

// Each getter checks one value located at `at`. When the check fails it adds one problem to
// `sink` and returns nullopt (or false / nullptr); it never throws.

std::optional<std::string> read_string(const json& v, const std::string& at, problem_sink& sink);
std::optional<bool> read_boolean(const json& v, const std::string& at, problem_sink& sink);
// A JSON integer (not a fraction such as 2.0) in [lo, hi]: "must be an integer, not a number",
// "12 is above 10", "-1 is below 0".
std::optional<std::int64_t> read_integer(const json& v, const std::string& at, problem_sink& sink,
                                         std::int64_t lo, std::int64_t hi);
// A finite number (an integer is a number too): "must be a number, not a string", "must be a
// finite number" (1e999 parses to infinity).
std::optional<double> read_number(const json& v, const std::string& at, problem_sink& sink);

// `what` names the expected value in the message: "must be <what>, not <type>". The default is
// "an array" / "an object"; readers say more ("an array of tracks").
const json* read_array(const json& v, const std::string& at, problem_sink& sink,
                       std::string_view what = "an array");
const json* read_object(const json& v, const std::string& at, problem_sink& sink,
                        std::string_view what = "an object");

// Arrays of one type: the array itself, then every element (each bad element is reported at its
// own pointer, "/labels/3"). nullopt when the array or any element is bad.
std::optional<std::vector<std::string>> read_strings(const json& v, const std::string& at,
                                                     problem_sink& sink);
std::optional<std::vector<double>> read_numbers(const json& v, const std::string& at,
                                                problem_sink& sink);
std::optional<std::vector<std::int64_t>> read_integers(const json& v, const std::string& at,
                                                       problem_sink& sink, std::int64_t lo,
                                                       std::int64_t hi);

// ---------------------------------------------------------------------------------------------
// Objects with a closed set of keys

// Whether member names beginning with "x-" are extensions that the reader ignores.
enum class extensions { ignored, rejected };

// A checked view of one JSON object. Construction checks that the value is an object (else one
// problem, and ok() is false: every getter then returns nullopt silently) and reports every
// member whose name is not in `known` as a soft problem at the member's pointer: "unknown field
// 'confidnce' (known here: label, level, start)". Getters of a field take its name; the field's
// location is pointer_child(at(), name). A required field that is absent is reported at the
// object: "missing required field 'end'".
class json_object {
 public:
  json_object(const json& v, std::string at, problem_sink& sink,
              std::initializer_list<std::string_view> known, extensions x = extensions::ignored,
              std::string_view what = "an object");
  // The view keeps a pointer to the value: a temporary would dangle.
  json_object(json&&, std::string, problem_sink&, std::initializer_list<std::string_view>,
              extensions = extensions::ignored, std::string_view = "an object") = delete;

  bool ok() const { return object_ != nullptr; }
  const std::string& at() const { return at_; }
  std::string at(std::string_view key) const { return pointer_child(at_, key); }
  const json* value() const { return object_; }
  problem_sink& sink() const { return *sink_; }

  // The member, or nullptr. required() reports an absent member; optional() does not.
  const json* required(std::string_view key) const;
  const json* optional(std::string_view key) const;
  bool has(std::string_view key) const { return optional(key) != nullptr; }

  // Required fields of each type (nullopt: missing or bad, reported).
  std::optional<std::string> string(std::string_view key) const;
  std::optional<bool> boolean(std::string_view key) const;
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi) const;
  std::optional<double> number(std::string_view key) const;
  std::optional<std::vector<std::string>> strings(std::string_view key) const;
  std::optional<std::vector<double>> numbers(std::string_view key) const;
  std::optional<std::vector<std::int64_t>> integers(std::string_view key, std::int64_t lo,
                                                    std::int64_t hi) const;
  const json* array(std::string_view key, std::string_view what = "an array") const;
  // A nested object with its own closed set of keys (not ok() when missing or not an object).
  json_object object(std::string_view key, std::initializer_list<std::string_view> known,
                     extensions x = extensions::ignored) const;

  // Optional fields: `fallback` when absent; nullopt when present but bad (reported).
  std::optional<std::string> string_or(std::string_view key, std::string fallback) const;
  std::optional<bool> boolean_or(std::string_view key, bool fallback) const;
  std::optional<std::int64_t> integer_or(std::string_view key, std::int64_t lo, std::int64_t hi,
                                         std::int64_t fallback) const;
  std::optional<double> number_or(std::string_view key, double fallback) const;

  // A string or null. Absent (when !required) or null gives an empty inner optional; any other
  // type is reported and gives nullopt.
  std::optional<std::optional<std::string>> string_or_null(std::string_view key,
                                                           bool required = false) const;
  // An integer in [lo, hi] or null, in the same way.
  std::optional<std::optional<std::int64_t>> integer_or_null(std::string_view key, std::int64_t lo,
                                                             std::int64_t hi,
                                                             bool required = false) const;

 private:
  json_object(std::string at, problem_sink& sink) : at_(std::move(at)), sink_(&sink) {}
  const json* object_ = nullptr;
  std::string at_;
  problem_sink* sink_ = nullptr;
};

}  // namespace maherp::runtime::detail
