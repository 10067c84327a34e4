// Name tables of option enums: one array of names per spelling, indexed by the enum's value, so
// that each enum's parse_X and X_name read the same table and cannot disagree. An enum written
// differently in files and on the command line has two tables (docs/architecture.md).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace maherp::runtime {

// The value whose name is `name` in `names` (names[i] names the value i); empty for any other.
template <class E, std::size_t N>
constexpr std::optional<E> parse_option_name(const std::array<std::string_view, N>& names,
                                             std::string_view name) {
  for (std::size_t i = 0; i < N; ++i)
    if (names[i] == name) return static_cast<E>(i);
  return std::nullopt;
}

// The name of `value` in `names`.
template <class E, std::size_t N>
constexpr std::string_view option_name(const std::array<std::string_view, N>& names, E value) {
  return names[static_cast<std::size_t>(value)];
}

}  // namespace maherp::runtime
