// Reads a whole file into memory with a clear message when it cannot: the one way every reader
// (task files, tables, intervals, data-set manifests, network files) loads its input.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace maherp::runtime {

// Inputs larger than this are refused before they are read (a task, tables or intervals file is
// kilobytes to a few megabytes; 256 MiB means a wrong file).
inline constexpr std::size_t read_file_max_bytes = std::size_t{256} << 20;

// Either the bytes of the file or a sentence saying why not, naming the file:
//   "'x.json' is a directory, not a file", "cannot read 'x.json': No such file or directory",
//   "'x.json' is too large (300 MiB; the limit is 256 MiB)".
struct read_file_result {
  std::optional<std::string> text;
  std::string error;  // empty exactly when text is set
  explicit operator bool() const { return text.has_value(); }
};

// Reads every byte of `path` (binary, no newline translation). Never throws for a bad path.
read_file_result read_file(const std::filesystem::path& path,
                           std::size_t max_bytes = read_file_max_bytes);

}  // namespace maherp::runtime
