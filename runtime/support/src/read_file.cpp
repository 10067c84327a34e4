// The one whole-file reader of maherp (see read_file.hpp).
#include "maherp/runtime/read_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace maherp::runtime {

read_file_result read_file(const std::filesystem::path& path, std::size_t max_bytes) {
  read_file_result r;
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    r.error = fmt::format("'{}' is a directory, not a file", name);
    return r;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    r.error = fmt::format("cannot read '{}': {}", name, std::strerror(errno));
    return r;
  }
  // A regular file's size is known before reading; a pipe's is not (then the check runs after).
  const auto size = std::filesystem::file_size(path, ec);
  auto too_large = [&](std::uintmax_t bytes) {
    r.error = fmt::format("'{}' is too large ({} MiB; the limit is {} MiB)", name, bytes >> 20,
                          max_bytes >> 20);
    return r;
  };
  if (!ec && size > max_bytes) return too_large(size);
  if (!ec && std::filesystem::is_regular_file(path, ec) && !ec) {
    // Known size: one read into the final string (no stream buffer growing and copying); what
    // a file that grew meanwhile holds beyond that size is appended after it.
    std::string text(static_cast<std::size_t>(size), '\0');
    in.read(text.data(), static_cast<std::streamsize>(size));
    if (in.bad()) {
      r.error = fmt::format("cannot read '{}': {}", name, std::strerror(errno));
      return r;
    }
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (in) {
      std::ostringstream rest;
      rest << in.rdbuf();
      text += std::move(rest).str();
    }
    if (text.size() > max_bytes) return too_large(text.size());
    r.text = std::move(text);
    return r;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    r.error = fmt::format("cannot read '{}': {}", name, std::strerror(errno));
    return r;
  }
  std::string text = std::move(buffer).str();
  if (text.size() > max_bytes) return too_large(text.size());
  r.text = std::move(text);
  return r;
}

}  // namespace maherp::runtime
