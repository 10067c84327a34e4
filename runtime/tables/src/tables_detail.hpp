// Internals shared by the tables loader and validator.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace maherp::runtime::detail {

// A field that failed a check: its JSON pointer and why. Thrown inside the loader only; the
// public entry points turn it into a runtime::problem.
struct bad_field {
  std::string where;
  std::string why;
};

// JSON pointers of a member and of an element: at("/labels", 3) == "/labels/3".
inline std::string at(const std::string& base, std::string_view key) {
  return base + "/" + std::string(key);
}
inline std::string at(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

}  // namespace maherp::runtime::detail
