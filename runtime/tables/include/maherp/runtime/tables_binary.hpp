// The binary encoding of the runtime tables: the same fields as the JSON form (tables version 1),
// fixed-width and little-endian, with a checksum, for fast start-up. Byte layout: docs/tables.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "maherp/runtime/tables.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace maherp::runtime {

// The first 8 bytes of every binary tables file.
inline constexpr std::string_view tables_binary_magic{"MAHERPTB", 8};
// Version 1 encodes tables version 1 (`tables_format_version`).
inline constexpr std::uint32_t tables_binary_version = 1;
// magic (8), version (4), flags (4), payload size (8), checksum (8); the payload follows.
inline constexpr std::size_t tables_binary_header_size = 32;

// Every field of `t`, the log arrays of the durations included, in the documented order.
// Deterministic: equal tables give equal bytes. Little-endian hosts only (checked at compile
// time).
std::string write_tables_binary(const tables& t);

// Decodes, then checks the semantic rules (validate_tables) and the log arrays; stops at the
// first problem. Never throws on bad input and never allocates more than a small multiple of the
// input's size.
result<tables> load_tables_binary(std::string_view bytes);

// Whether the bytes begin with tables_binary_magic (what load_tables_file sniffs).
bool is_tables_binary(std::string_view bytes);

// The payload checksum of the header (docs/tables.md, "Checksum").
std::uint64_t tables_binary_checksum(std::string_view payload);

}  // namespace maherp::runtime
