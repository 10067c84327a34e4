// Reads argv against the flags a subcommand declared, and converts option values.
#include "args.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace maherp::cli {

args& args::flag(std::string name, std::string short_alias) {
  if (!short_alias.empty()) aliases_[short_alias] = name;
  flags_.insert(std::move(name));
  return *this;
}

args& args::option(std::string name, std::string short_alias) {
  if (!short_alias.empty()) aliases_[short_alias] = name;
  options_.insert(std::move(name));
  return *this;
}

args& args::alias(std::string long_alias, std::string name) {
  long_aliases_[std::move(long_alias)] = std::move(name);
  return *this;
}

void args::parse(std::span<const std::string_view> argv) {
  bool only_positional = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    std::string_view a = argv[i];
    if (only_positional || a.size() < 2 || a[0] != '-') {
      positional_.emplace_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    std::string name;
    std::optional<std::string> inline_value;
    if (a.starts_with("--")) {
      auto eq = a.find('=');
      name =
          std::string(a.substr(2, eq == std::string_view::npos ? std::string_view::npos : eq - 2));
      if (eq != std::string_view::npos) inline_value = std::string(a.substr(eq + 1));
      if (auto it = long_aliases_.find(name); it != long_aliases_.end()) name = it->second;
    } else {
      auto it = aliases_.find(a.substr(1));
      if (it == aliases_.end()) throw usage_error{"unknown option '" + std::string(a) + "'"};
      name = it->second;
    }
    if (flags_.contains(name)) {
      if (inline_value) throw usage_error{"option '--" + name + "' takes no value"};
      seen_flags_.insert(name);
    } else if (options_.contains(name)) {
      if (!inline_value) {
        if (i + 1 >= argv.size())
          throw usage_error{"option '" + std::string(a) + "' needs a value"};
        inline_value = std::string(argv[++i]);
      }
      values_[name] = *inline_value;
    } else {
      throw usage_error{"unknown option '" + std::string(a) + "'"};
    }
  }
}

bool args::has(std::string_view name) const {
  return seen_flags_.contains(name);
}

std::optional<std::string> args::value(std::string_view name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

// ---------------------------------------------------------------------------------------------
// Parsers

std::optional<std::int64_t> parse_integer(std::string_view text) {
  std::int64_t x = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  auto [end, ec] = std::from_chars(first, last, x);
  if (text.empty() || ec != std::errc() || end != last) return std::nullopt;
  return x;
}

std::optional<double> parse_number(std::string_view text) {
  double x = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  // `general`: fixed or scientific, never hex. It reads "inf" and "nan", which the finiteness
  // check turns away.
  auto [end, ec] = std::from_chars(first, last, x, std::chars_format::general);
  if (text.empty() || ec != std::errc() || end != last || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<double> parse_seconds(std::string_view text) {
  double x = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  auto [end, ec] = std::from_chars(first, last, x, std::chars_format::general);
  if (ec != std::errc() || end == first) return std::nullopt;
  const std::string_view unit(end, static_cast<std::size_t>(last - end));
  double scale = 0;
  if (unit.empty() || unit == "s") {
    scale = 1;
  } else if (unit == "ms") {
    scale = 1e-3;
  } else if (unit == "min") {
    scale = 60;
  }
  if (scale == 0 || !std::isfinite(x) || x < 0) return std::nullopt;
  return x * scale;
}

namespace {

std::vector<std::string> split_commas(std::string_view text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (true) {
    std::size_t comma = text.find(',', begin);
    out.emplace_back(
        text.substr(begin, comma == std::string_view::npos ? text.size() - begin : comma - begin));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Typed getters

void args::bad_value(std::string_view name, std::string_view what, const std::string& value) const {
  throw usage_error{fmt::format("--{}: must be {}, not '{}'", name, what, value)};
}

std::optional<std::int64_t> args::integer(std::string_view name, std::int64_t lo,
                                          std::int64_t hi) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  auto x = parse_integer(*v);
  if (!x || *x < lo || *x > hi)
    bad_value(name, fmt::format("a whole number in {}..{}", lo, hi), *v);
  return x;
}

std::optional<std::uint64_t> args::unsigned_integer(std::string_view name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  std::uint64_t x = 0;
  auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (v->empty() || ec != std::errc() || end != v->data() + v->size()) {
    bad_value(name, "a whole number in 0..18446744073709551615", *v);
  }
  return x;
}

std::optional<double> args::number(std::string_view name, double lo, double hi) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  auto x = parse_number(*v);
  if (!x || *x < lo || *x > hi) bad_value(name, fmt::format("a number in {:g}..{:g}", lo, hi), *v);
  return x;
}

std::optional<double> args::seconds(std::string_view name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  auto x = parse_seconds(*v);
  if (!x) bad_value(name, "a time (12.5, 12.5s, 250ms, 2min)", *v);
  return x;
}

std::optional<std::vector<std::string>> args::list(std::string_view name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  auto items = split_commas(*v);
  for (const auto& item : items) {
    if (item.empty()) bad_value(name, "a comma-separated list with no empty item", *v);
  }
  return items;
}

std::optional<std::vector<std::int64_t>> args::integer_list(std::string_view name, std::int64_t lo,
                                                            std::int64_t hi) const {
  auto items = list(name);
  if (!items) return std::nullopt;
  std::vector<std::int64_t> out;
  for (const auto& item : *items) {
    auto x = parse_integer(item);
    if (!x || *x < lo || *x > hi) {
      bad_value(name, fmt::format("comma-separated whole numbers in {}..{}", lo, hi), *value(name));
    }
    out.push_back(*x);
  }
  return out;
}

std::optional<std::vector<double>> args::number_list(std::string_view name,
                                                     std::size_t count) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  auto items = split_commas(*v);
  std::vector<double> out;
  for (const auto& item : items) {
    auto x = parse_number(item);
    if (!x) break;
    out.push_back(*x);
  }
  if (out.size() != count || items.size() != count) {
    bad_value(name, fmt::format("{} comma-separated numbers", count), *v);
  }
  return out;
}

}  // namespace maherp::cli
