// Content-Length framing of the base protocol, robust against garbage on the stream.
#include "maherp/lsp/transport.hpp"

#include <algorithm>
#include <charconv>
#include <vector>

namespace maherp::lsp {

namespace {

// Header lines longer than this are garbage: the rest of such a line is consumed, not stored.
constexpr std::size_t max_header_line = 4096;

// Reads one line (up to '\n', which is consumed; a trailing '\r' is dropped). False at EOF before
// any byte of the line.
bool read_line(std::istream& in, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  bool any = false;
  std::streambuf* sb = in.rdbuf();
  for (;;) {
    int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') break;
    if (line.size() < max_header_line) {
      line.push_back(static_cast<char>(c));
    } else {
      too_long = true;
    }
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

bool iequals_prefix(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    char a = s[i], b = prefix[i];
    if (a >= 'A' && a <= 'Z') a = static_cast<char>(a - 'A' + 'a');
    if (b >= 'A' && b <= 'Z') b = static_cast<char>(b - 'A' + 'a');
    if (a != b) return false;
  }
  return true;
}

}  // namespace

read_status read_message(std::istream& in, std::string& body, std::string& error) {
  body.clear();
  error.clear();
  std::string line;
  bool too_long = false;
  bool have_length = false;
  bool bad = false;
  std::size_t length = 0;
  std::size_t lines = 0;
  for (;;) {
    if (!read_line(in, line, too_long)) return read_status::eof;
    if (line.empty() && !too_long) {
      if (lines == 0) continue;  // blank lines between messages
      break;
    }
    ++lines;
    constexpr std::string_view key = "content-length:";
    if (!too_long && iequals_prefix(line, key)) {
      std::string_view v = std::string_view(line).substr(key.size());
      while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
      while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
      std::size_t n = 0;
      auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
      if (ec == std::errc{} && p == v.data() + v.size() && !v.empty()) {
        length = n;
        have_length = true;
      } else {
        bad = true;
        error = "invalid Content-Length header";
      }
    } else if (too_long || line.find(':') == std::string::npos) {
      bad = true;
      if (error.empty()) error = "malformed header line";
    }
  }
  if (!have_length) {
    if (error.empty()) error = "no Content-Length header";
    return read_status::bad_header;
  }
  if (length > max_message_bytes) {
    // Skip the body so that the next message can still be read.
    std::vector<char> scratch(1 << 16);
    std::size_t left = length;
    while (left > 0) {
      auto chunk = static_cast<std::streamsize>(std::min(left, scratch.size()));
      in.read(scratch.data(), chunk);
      if (in.gcount() < chunk) return read_status::eof;
      left -= static_cast<std::size_t>(chunk);
    }
    error = "message of " + std::to_string(length) + " bytes is larger than the limit";
    return read_status::bad_header;
  }
  body.resize(length);
  in.read(body.data(), static_cast<std::streamsize>(length));
  if (static_cast<std::size_t>(in.gcount()) < length) return read_status::eof;
  if (bad) return read_status::bad_header;  // a Content-Length among garbage lines: body consumed
  return read_status::message;
}

void write_message(std::ostream& out, std::string_view body) {
  out << "Content-Length: " << body.size() << "\r\n\r\n";
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.flush();
}

}  // namespace maherp::lsp
