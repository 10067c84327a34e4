// Writes output files atomically: a temporary file beside the target, then rename.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace maherp::runtime {

// Writes `bytes` to `path` via a temporary file in the same directory and a rename, so that a
// failed write never leaves a truncated file and never destroys what was there before.
// Returns an error message on failure (nothing at `path` changed), std::nullopt on success.
std::optional<std::string> write_file_atomically(const std::filesystem::path& path,
                                                 std::string_view bytes);

}  // namespace maherp::runtime
