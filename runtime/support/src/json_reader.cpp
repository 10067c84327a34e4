// The internal JSON reader (see maherp/runtime/detail/json_reader.hpp).
#include "maherp/runtime/detail/json_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace maherp::runtime::detail {

std::string pointer_token(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string pointer_child(std::string_view at, std::string_view key) {
  std::string out(at);
  out += '/';
  out += pointer_token(key);
  return out;
}

std::string pointer_child(std::string_view at, std::size_t index) {
  std::string out(at);
  out += '/';
  out += std::to_string(index);
  return out;
}

void problem_sink::add(std::string location, std::string reason) {
  if (problems_.size() < max_) {
    problems_.push_back({std::move(location), std::move(reason)});
  } else if (!truncated_) {
    truncated_ = true;
    problems_.push_back({"", fmt::format("too many problems; stopped after {}", max_)});
  }
}

void problem_sink::add_soft(std::string location, std::string reason) {
  if (problems_.size() < max_) ++soft_;
  add(std::move(location), std::move(reason));
}

namespace {

// nlohmann's DOM builder behind a SAX handler that follows the JSON pointer of the value being
// read, so that a key given twice (which nlohmann would silently collapse to the last one) is
// reported where it is, and a syntax error is kept with its byte offset. (A SAX handler rather
// than a parse callback: the callback parser keeps a second stack and costs about a third more.)
class located_dom_parser {
 public:
  using dom = nlohmann::detail::json_sax_dom_parser<json>;

  located_dom_parser(json& root, problem_sink& duplicates) : dom_(root, false), sink_(duplicates) {}

  bool null() { return value(dom_.null()); }
  bool boolean(bool v) { return value(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return value(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return value(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return value(dom_.number_float(v, s));
  }
  bool string(json::string_t& v) { return value(dom_.string(v)); }
  bool binary(json::binary_t& v) { return value(dom_.binary(v)); }
  bool start_object(std::size_t n) {
    frames_.push_back({false, 0, nullptr, {}});
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    auto& f = frames_.back();
    auto [it, inserted] = f.keys.insert(k);
    f.key = &*it;  // set nodes do not move
    if (!inserted) sink_.add_soft(path(), fmt::format("duplicate key '{}'", k));
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return value(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    frames_.push_back({true, 0, nullptr, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return value(dom_.end_array());
  }
  template <class Exception>
  bool parse_error(std::size_t byte, const std::string& /*token*/, const Exception& e) {
    error_byte_ = byte;
    error_ = e.what();
    return false;
  }

  const std::optional<std::string>& error() const { return error_; }
  std::size_t error_byte() const { return error_byte_; }

 private:
  struct frame {
    bool array;
    std::size_t index;
    const std::string* key;  // the current key of an object, in `keys`
    std::set<std::string> keys;
  };

  // A value of the enclosing array is complete: the next one has the next index.
  bool value(bool ok) {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return ok;
  }

  std::string path() const {
    std::string p;
    for (const auto& f : frames_) {
      p += '/';
      p += f.array ? std::to_string(f.index) : pointer_token(*f.key);
    }
    return p;
  }

  dom dom_;
  problem_sink& sink_;
  std::vector<frame> frames_;
  std::optional<std::string> error_;
  std::size_t error_byte_ = 0;
};

std::string join_keys(std::initializer_list<std::string_view> known) {
  std::string list;
  for (auto k : known) {
    if (!list.empty()) list += ", ";
    list += k;
  }
  return list;
}

}  // namespace

std::string line_column(std::string_view text, std::size_t byte) {
  byte = std::min(byte, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return fmt::format("line {}, column {}", line, column);
}

// nlohmann's text reads "[json.exception.parse_error.101] parse error at line 1, column 2:
// syntax error while parsing value - ..."; keep the explanation after its own location.
std::string explanation(std::string what) {
  auto pos = what.find("parse error");
  if (pos != std::string::npos) {
    auto colon = what.find(": ", pos);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  // out_of_range 406 ("number overflow parsing '1e999'") has no position: drop the id prefix.
  if (what.starts_with("[json.exception.")) {
    auto close = what.find("] ");
    if (close != std::string::npos) return what.substr(close + 2);
  }
  return what;
}

std::optional<json> parse_json(std::string_view text, problem_sink& sink) {
  // Duplicates are collected apart and only kept when the text parses: a syntax error is then
  // the one problem reported.
  problem_sink duplicates(json_max_problems);
  json root;
  try {
    located_dom_parser handler(root, duplicates);
    const bool ok = json::sax_parse(text.begin(), text.end(), &handler);
    if (!ok || handler.error()) {
      const std::size_t byte = handler.error_byte();
      sink.add("", fmt::format("not valid JSON at {}: {}", line_column(text, byte ? byte - 1 : 0),
                               explanation(handler.error().value_or("unexpected end"))));
      return std::nullopt;
    }
  } catch (const std::exception& e) {
    sink.add("", fmt::format("not valid JSON: {}", explanation(e.what())));
    return std::nullopt;
  }
  for (auto& p : duplicates.take()) sink.add_soft(std::move(p.location), std::move(p.reason));
  return root;
}

std::string type_phrase(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    default:
      return "an unexpected value";
  }
}

std::string show_value(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::optional<std::string> read_string(const json& v, const std::string& at, problem_sink& sink) {
  if (!v.is_string()) {
    sink.add(at, fmt::format("must be a string, not {}", type_phrase(v)));
    return std::nullopt;
  }
  return v.get<std::string>();
}

std::optional<bool> read_boolean(const json& v, const std::string& at, problem_sink& sink) {
  if (!v.is_boolean()) {
    sink.add(at, fmt::format("must be true or false, not {}", type_phrase(v)));
    return std::nullopt;
  }
  return v.get<bool>();
}

std::optional<std::int64_t> read_integer(const json& v, const std::string& at, problem_sink& sink,
                                         std::int64_t lo, std::int64_t hi) {
  if (v.is_number_unsigned()) {
    // Above INT64_MAX it cannot be converted; compare unsigned first.
    auto u = v.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) {
      sink.add(at, fmt::format("{} is above {}", u, hi));
      return std::nullopt;
    }
    auto x = static_cast<std::int64_t>(u);
    if (x < lo) {
      sink.add(at, fmt::format("{} is below {}", x, lo));
      return std::nullopt;
    }
    return x;
  }
  if (!v.is_number_integer()) {
    sink.add(at, fmt::format("must be an integer, not {} {}", type_phrase(v), show_value(v)));
    return std::nullopt;
  }
  auto x = v.get<std::int64_t>();
  if (x < lo) {
    sink.add(at, fmt::format("{} is below {}", x, lo));
    return std::nullopt;
  }
  if (x > hi) {
    sink.add(at, fmt::format("{} is above {}", x, hi));
    return std::nullopt;
  }
  return x;
}

std::optional<double> read_number(const json& v, const std::string& at, problem_sink& sink) {
  if (!v.is_number()) {
    sink.add(at, fmt::format("must be a number, not {}", type_phrase(v)));
    return std::nullopt;
  }
  double x = v.get<double>();
  if (!std::isfinite(x)) {
    sink.add(at, "must be a finite number");
    return std::nullopt;
  }
  return x;
}

const json* read_array(const json& v, const std::string& at, problem_sink& sink,
                       std::string_view what) {
  if (!v.is_array()) {
    sink.add(at, fmt::format("must be {}, not {}", what, type_phrase(v)));
    return nullptr;
  }
  return &v;
}

const json* read_object(const json& v, const std::string& at, problem_sink& sink,
                        std::string_view what) {
  if (!v.is_object()) {
    sink.add(at, fmt::format("must be {}, not {}", what, type_phrase(v)));
    return nullptr;
  }
  return &v;
}

namespace {

// Reads every element with `one`; nullopt when the array or any element is bad. `fast` accepts
// an element without building its pointer (most elements of a long array are fine, and a pointer
// string per element would cost more than the parse); the others go through `one`, which reports.
template <class T, class Fast, class Read>
std::optional<std::vector<T>> read_list(const json& v, const std::string& at, problem_sink& sink,
                                        std::string_view what, Fast fast, Read one) {
  if (!read_array(v, at, sink, what)) return std::nullopt;
  std::vector<T> out;
  out.reserve(v.size());
  bool ok = true;
  for (std::size_t i = 0; i < v.size() && !sink.full(); ++i) {
    if (auto x = fast(v[i])) {
      out.push_back(std::move(*x));
    } else if (auto y = one(v[i], pointer_child(at, i))) {
      out.push_back(std::move(*y));
    } else {
      ok = false;
    }
  }
  if (!ok || sink.full()) return std::nullopt;
  return out;
}

}  // namespace

std::optional<std::vector<std::string>> read_strings(const json& v, const std::string& at,
                                                     problem_sink& sink) {
  return read_list<std::string>(
      v, at, sink, "an array of strings",
      [](const json& e) {
        return e.is_string() ? std::optional<std::string>(e.get<std::string>()) : std::nullopt;
      },
      [&](const json& e, const std::string& a) { return read_string(e, a, sink); });
}

std::optional<std::vector<double>> read_numbers(const json& v, const std::string& at,
                                                problem_sink& sink) {
  return read_list<double>(
      v, at, sink, "an array of numbers",
      [](const json& e) {
        if (!e.is_number()) return std::optional<double>();
        const double x = e.get<double>();
        return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
      },
      [&](const json& e, const std::string& a) { return read_number(e, a, sink); });
}

std::optional<std::vector<std::int64_t>> read_integers(const json& v, const std::string& at,
                                                       problem_sink& sink, std::int64_t lo,
                                                       std::int64_t hi) {
  return read_list<std::int64_t>(
      v, at, sink, "an array of integers",
      [lo, hi](const json& e) {
        if (!e.is_number_integer() || e.is_number_unsigned()) return std::optional<std::int64_t>();
        const auto x = e.get<std::int64_t>();
        return x >= lo && x <= hi ? std::optional<std::int64_t>(x) : std::nullopt;
      },
      [&](const json& e, const std::string& a) { return read_integer(e, a, sink, lo, hi); });
}

json_object::json_object(const json& v, std::string at, problem_sink& sink,
                         std::initializer_list<std::string_view> known, extensions x,
                         std::string_view what)
    : at_(std::move(at)), sink_(&sink) {
  if (!read_object(v, at_, sink, what)) return;
  object_ = &v;
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string& key = it.key();
    if (x == extensions::ignored && key.starts_with("x-")) continue;
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    sink.add_soft(pointer_child(at_, key),
                  fmt::format("unknown field '{}' (known here: {})", key, join_keys(known)));
  }
}

const json* json_object::optional(std::string_view key) const {
  if (!object_) return nullptr;
  auto it = object_->find(key);
  return it == object_->end() ? nullptr : &*it;
}

const json* json_object::required(std::string_view key) const {
  if (!object_) return nullptr;
  const json* v = optional(key);
  if (!v) sink_->add(at_, fmt::format("missing required field '{}'", key));
  return v;
}

std::optional<std::string> json_object::string(std::string_view key) const {
  const json* v = required(key);
  return v ? read_string(*v, at(key), *sink_) : std::nullopt;
}

std::optional<bool> json_object::boolean(std::string_view key) const {
  const json* v = required(key);
  return v ? read_boolean(*v, at(key), *sink_) : std::nullopt;
}

std::optional<std::int64_t> json_object::integer(std::string_view key, std::int64_t lo,
                                                 std::int64_t hi) const {
  const json* v = required(key);
  return v ? read_integer(*v, at(key), *sink_, lo, hi) : std::nullopt;
}

std::optional<double> json_object::number(std::string_view key) const {
  const json* v = required(key);
  return v ? read_number(*v, at(key), *sink_) : std::nullopt;
}

std::optional<std::vector<std::string>> json_object::strings(std::string_view key) const {
  const json* v = required(key);
  return v ? read_strings(*v, at(key), *sink_) : std::nullopt;
}

std::optional<std::vector<double>> json_object::numbers(std::string_view key) const {
  const json* v = required(key);
  return v ? read_numbers(*v, at(key), *sink_) : std::nullopt;
}

std::optional<std::vector<std::int64_t>> json_object::integers(std::string_view key,
                                                               std::int64_t lo,
                                                               std::int64_t hi) const {
  const json* v = required(key);
  return v ? read_integers(*v, at(key), *sink_, lo, hi) : std::nullopt;
}

const json* json_object::array(std::string_view key, std::string_view what) const {
  const json* v = required(key);
  return v ? read_array(*v, at(key), *sink_, what) : nullptr;
}

json_object json_object::object(std::string_view key, std::initializer_list<std::string_view> known,
                                extensions x) const {
  const json* v = required(key);
  if (!v) return json_object(at(key), *sink_);
  return json_object(*v, at(key), *sink_, known, x);
}

std::optional<std::string> json_object::string_or(std::string_view key,
                                                  std::string fallback) const {
  if (!object_) return std::nullopt;
  const json* v = optional(key);
  return v ? read_string(*v, at(key), *sink_) : std::optional<std::string>(std::move(fallback));
}

std::optional<bool> json_object::boolean_or(std::string_view key, bool fallback) const {
  if (!object_) return std::nullopt;
  const json* v = optional(key);
  return v ? read_boolean(*v, at(key), *sink_) : std::optional<bool>(fallback);
}

std::optional<std::int64_t> json_object::integer_or(std::string_view key, std::int64_t lo,
                                                    std::int64_t hi, std::int64_t fallback) const {
  if (!object_) return std::nullopt;
  const json* v = optional(key);
  return v ? read_integer(*v, at(key), *sink_, lo, hi) : std::optional<std::int64_t>(fallback);
}

std::optional<double> json_object::number_or(std::string_view key, double fallback) const {
  if (!object_) return std::nullopt;
  const json* v = optional(key);
  return v ? read_number(*v, at(key), *sink_) : std::optional<double>(fallback);
}

std::optional<std::optional<std::string>> json_object::string_or_null(std::string_view key,
                                                                      bool required_) const {
  if (!object_) return std::nullopt;
  const json* v = required_ ? required(key) : optional(key);
  if (!v) {
    if (required_) return std::nullopt;
    return std::optional<std::string>();
  }
  if (v->is_null()) return std::optional<std::string>();
  if (!v->is_string()) {
    sink_->add(at(key), fmt::format("must be a string or null, not {}", type_phrase(*v)));
    return std::nullopt;
  }
  return std::optional<std::string>(v->get<std::string>());
}

std::optional<std::optional<std::int64_t>> json_object::integer_or_null(std::string_view key,
                                                                        std::int64_t lo,
                                                                        std::int64_t hi,
                                                                        bool required_) const {
  if (!object_) return std::nullopt;
  const json* v = required_ ? required(key) : optional(key);
  if (!v) {
    if (required_) return std::nullopt;
    return std::optional<std::int64_t>();
  }
  if (v->is_null()) return std::optional<std::int64_t>();
  auto x = read_integer(*v, at(key), *sink_, lo, hi);
  if (!x) return std::nullopt;
  return std::optional<std::int64_t>(*x);
}

}  // namespace maherp::runtime::detail
