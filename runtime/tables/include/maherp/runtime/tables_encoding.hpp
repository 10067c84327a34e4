// The two encodings of runtime tables a front end can be asked to write (`maherp compile` and
// `maherp convert` --format, Python's Tables.save(format=)): one enum, one parser, one list of
// names for the message.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "maherp/runtime/option_names.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::runtime {

enum class tables_encoding { json, binary };
inline constexpr std::array<std::string_view, 2> tables_encoding_names{"json", "binary"};
inline constexpr std::string_view tables_encoding_choices = "json or binary";
inline std::optional<tables_encoding> parse_tables_encoding(std::string_view name) {
  return parse_option_name<tables_encoding>(tables_encoding_names, name);
}
inline std::string_view tables_encoding_name(tables_encoding f) {
  return option_name(tables_encoding_names, f);
}

// The bytes of `t` in format `f` (write_tables or write_tables_binary).
inline std::string encode_tables(const tables& t, tables_encoding f) {
  return f == tables_encoding::binary ? write_tables_binary(t) : write_tables(t);
}

}  // namespace maherp::runtime
