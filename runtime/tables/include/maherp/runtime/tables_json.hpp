// The JSON form of the runtime tables (`maherp.tables`, version 1): a deterministic writer and a
// validating loader that names the failing field as a JSON pointer. Fields: docs/tables.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/result.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

// Tolerance on |sum - 1| for a pmf, an initial distribution or a transition row, and on the
// consistency of survival and hazard with the pmf. Loose enough for hand-written tables with a
// few decimals per entry, tight enough to catch an unnormalised row.
inline constexpr double tables_sum_tolerance = 1e-6;
// Largest duration support the loader accepts (the language's limit).
inline constexpr int tables_max_support = 100000;
// Largest number of labels, slots per composite and streams the loader accepts (keeps the L × L
// tables within memory before anything is allocated).
inline constexpr std::size_t tables_max_labels = 20000;
inline constexpr std::size_t tables_max_slots = 64;

// Deterministic JSON text: fixed key order, numbers in their shortest round-trip form, small
// arrays on one line, "\n" line ends and a final newline. load_tables of the result gives back
// equal tables.
std::string write_tables(const tables& t);

// The JSON loader stops collecting after this many problems (and says so in one last problem).
inline constexpr std::size_t tables_max_problems = 50;

// Parses and validates. Never throws on bad input. Each problem is located by a JSON pointer
// ("at /labels/3/duration/pmf/0: probability -0.1 is negative"; empty for the whole document).
// The JSON loader reports every structural problem (a missing field, a wrong type, a size, an
// unknown name or key, a duplicate key), up to tables_max_problems; the rules of validate_tables
// run only on sound structure and give the first rule broken. load_tables_file reads JSON or the
// binary encoding (tables_binary.hpp); io_error when the file could not be read at all.
result<tables> load_tables(std::string_view json_text);
result<tables> load_tables_file(const std::filesystem::path& path);

// The semantic rules alone, for tables built in memory (e.g. by lowering, before writing):
// sizes, indices, probabilities, hazards, converse symmetry. nullopt when they hold.
std::optional<problem> validate_tables(const tables& t);

}  // namespace maherp::runtime
