// Reads a whole file into memory with a clear message when it cannot: the one way every reader
// (task files, tables, intervals, data-set manifests, network files) loads its input.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "maherp/runtime/result.hpp"

namespace maherp::runtime {

// Inputs larger than this are refused before they are read (a task, tables or intervals file is
// kilobytes to a few megabytes; 256 MiB means a wrong file).
inline constexpr std::size_t read_file_max_bytes = std::size_t{256} << 20;

// Reads every byte of `path` (binary, no newline translation). Never throws for a bad path.
// Either the bytes of the file or, with io_error set, one problem whose reason names the file:
//   "'x.json' is a directory, not a file", "cannot read 'x.json': No such file or directory",
//   "'x.json' is too large (300 MiB; the limit is 256 MiB)".
result<std::string> read_file(const std::filesystem::path& path,
                              std::size_t max_bytes = read_file_max_bytes);

}  // namespace maherp::runtime
