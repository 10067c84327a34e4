// The one whole-file reader of maherp (see read_file.hpp).
#include "maherp/runtime/read_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace maherp::runtime {

result<std::string> read_file(const std::filesystem::path& path, std::size_t max_bytes) {
  result<std::string> r;
  r.io_error = true;  // until the bytes are read
  auto fail = [&](std::string reason) {
    r.problems.push_back(problem{{}, std::move(reason)});
    return r;
  };
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return fail(fmt::format("'{}' is a directory, not a file", name));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return fail(fmt::format("cannot read '{}': {}", name, std::strerror(errno)));
  }
  // A regular file's size is known before reading; a pipe's is not (then the check runs after).
  const auto size = std::filesystem::file_size(path, ec);
  auto too_large = [&](std::uintmax_t bytes) {
    return fail(fmt::format("'{}' is too large ({} MiB; the limit is {} MiB)", name, bytes >> 20,
                            max_bytes >> 20));
  };
  if (!ec && size > max_bytes) return too_large(size);
  if (!ec && std::filesystem::is_regular_file(path, ec) && !ec) {
    // Known size: one read into the final string (no stream buffer growing and copying); what
    // a file that grew meanwhile holds beyond that size is appended after it.
    std::string text(static_cast<std::size_t>(size), '\0');
    in.read(text.data(), static_cast<std::streamsize>(size));
    if (in.bad()) {
      return fail(fmt::format("cannot read '{}': {}", name, std::strerror(errno)));
    }
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (in) {
      std::ostringstream rest;
      rest << in.rdbuf();
      text += std::move(rest).str();
    }
    if (text.size() > max_bytes) return too_large(text.size());
    return result<std::string>::ok(std::move(text));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    return fail(fmt::format("cannot read '{}': {}", name, std::strerror(errno)));
  }
  std::string text = std::move(buffer).str();
  if (text.size() > max_bytes) return too_large(text.size());
  return result<std::string>::ok(std::move(text));
}

}  // namespace maherp::runtime
