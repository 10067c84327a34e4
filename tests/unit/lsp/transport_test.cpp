// The Content-Length framing: good messages, garbage between them, truncated streams.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "maherp/lsp/transport.hpp"

namespace maherp::lsp {
namespace {

TEST(transport, reads_framed_messages_and_skips_garbage_blocks) {
  std::istringstream in(
      "Content-Length: 2\r\n\r\n{}"
      "content-length:3\r\nContent-Type: x\r\n\r\n[1]"
      "garbage line\r\n\r\n"
      "Content-Length: 4\r\n\r\nnull");
  std::string body, error;
  ASSERT_EQ(read_message(in, body, error), read_status::message);
  EXPECT_EQ(body, "{}");
  ASSERT_EQ(read_message(in, body, error),
            read_status::message);  // case-insensitive, other headers
  EXPECT_EQ(body, "[1]");
  ASSERT_EQ(read_message(in, body, error), read_status::bad_header);
  EXPECT_EQ(error, "malformed header line");
  ASSERT_EQ(read_message(in, body, error), read_status::message);
  EXPECT_EQ(body, "null");
  EXPECT_EQ(read_message(in, body, error), read_status::eof);
}

TEST(transport, truncated_body_is_the_end_of_the_stream) {
  std::istringstream in("Content-Length: 10\r\n\r\nabc");
  std::string body, error;
  EXPECT_EQ(read_message(in, body, error), read_status::eof);
}

TEST(transport, bad_length_is_reported) {
  std::istringstream in("Content-Length: 12x\r\n\r\nContent-Length: 1\r\n\r\n1");
  std::string body, error;
  EXPECT_EQ(read_message(in, body, error), read_status::bad_header);
  EXPECT_EQ(error, "invalid Content-Length header");
  ASSERT_EQ(read_message(in, body, error), read_status::message);
  EXPECT_EQ(body, "1");
}

TEST(transport, writes_the_header) {
  std::ostringstream out;
  write_message(out, "{\"a\":1}");
  EXPECT_EQ(out.str(), "Content-Length: 7\r\n\r\n{\"a\":1}");
}

}  // namespace
}  // namespace maherp::lsp
