// The base protocol: messages framed by a `Content-Length` header, read from and written to
// streams.
#pragma once

#include <cstddef>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>

namespace maherp::lsp {

// A body larger than this is skipped unread (answered with a parse error).
inline constexpr std::size_t max_message_bytes = 64u << 20;

enum class read_status {
  message,     // `body` holds one message's content
  eof,         // the stream ended (possibly in the middle of a message)
  bad_header,  // a header block without a usable Content-Length, or a body too large: `error` says
               // which; the stream is positioned after it, so reading can go on
};

read_status read_message(std::istream& in, std::string& body, std::string& error);

// Writes `Content-Length: N\r\n\r\n` and the body, and flushes.
void write_message(std::ostream& out, std::string_view body);

}  // namespace maherp::lsp
