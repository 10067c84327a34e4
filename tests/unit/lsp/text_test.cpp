// Byte offsets to LSP positions and back, on hand-counted texts; and the lexer's tokens.
#include <gtest/gtest.h>

#include <string>

#include "maherp/lsp/text.hpp"

namespace maherp::lsp {
namespace {

// "aé🤖b\n": a (1 byte, 1 unit), é (2 bytes, 1 unit), 🤖 (4 bytes, 2 units), b (1 byte, 1
// unit).
const std::string mixed =
    "a\xc3\xa9\xf0\x9f\xa4\x96"
    "b\nxy";

TEST(line_index, utf16_columns_of_a_mixed_line) {
  line_index li(mixed);
  EXPECT_EQ(li.to_position(0), (position{0, 0}));
  EXPECT_EQ(li.to_position(1), (position{0, 1}));  // before é
  EXPECT_EQ(li.to_position(3), (position{0, 2}));  // before 🤖
  EXPECT_EQ(li.to_position(7), (position{0, 4}));  // before b
  EXPECT_EQ(li.to_position(8), (position{0, 5}));  // end of line 0
  EXPECT_EQ(li.to_position(9), (position{1, 0}));
  EXPECT_EQ(li.to_position(11), (position{1, 2}));
  EXPECT_EQ(li.end(), (position{1, 2}));
}

TEST(line_index, offsets_of_positions) {
  line_index li(mixed);
  EXPECT_EQ(li.to_offset(0, 2), 3u);
  EXPECT_EQ(li.to_offset(0, 3), 7u);  // inside the surrogate pair: after the emoji
  EXPECT_EQ(li.to_offset(0, 4), 7u);
  EXPECT_EQ(li.to_offset(0, 99), 8u);  // past the line's end: its end
  EXPECT_EQ(li.to_offset(1, 1), 10u);
  EXPECT_FALSE(li.to_offset(2, 0));  // no line 2
  EXPECT_FALSE(li.to_offset(-1, 0));
  EXPECT_FALSE(li.to_offset(0, -1));
}

TEST(line_index, the_three_line_terminators) {
  line_index li("a\r\nb\rc\nd");
  ASSERT_EQ(li.lines(), 4u);
  EXPECT_EQ(li.to_position(3), (position{1, 0}));  // after \r\n
  EXPECT_EQ(li.to_position(5), (position{2, 0}));  // after \r
  EXPECT_EQ(li.to_position(7), (position{3, 0}));
  EXPECT_EQ(li.line_end(0), 1u);
  EXPECT_EQ(li.to_position(2), (position{0, 1}));  // between \r and \n: still the end of line 0
}

TEST(line_index, invalid_utf8_counts_one_unit_per_byte) {
  line_index li(
      "\xff\xfe"
      "a");
  EXPECT_EQ(li.to_position(2), (position{0, 2}));
}

TEST(line_index, long_lines_use_checkpoints_and_agree_with_a_plain_count) {
  // 20000 code points alternating "a" (1 byte) and "é" (2 bytes), one UTF-16 unit each.
  std::string t;
  for (int i = 0; i < 20000; ++i) t += (i % 2) ? "\xc3\xa9" : "a";
  line_index li(t);
  // offset of code point k: k/2 * 3 + (k odd ? 1 : 0); its column is k.
  for (int k : {0, 1, 2, 2731, 2732, 9999, 19999}) {
    auto off = static_cast<std::uint32_t>(k / 2 * 3 + (k % 2));
    EXPECT_EQ(li.to_position(off), (position{0, static_cast<std::uint32_t>(k)})) << k;
    EXPECT_EQ(li.to_offset(0, k), off) << k;
  }
  position_cursor cur(li);
  for (int k = 0; k < 20000; k += 7) {
    auto off = static_cast<std::uint32_t>(k / 2 * 3 + (k % 2));
    EXPECT_EQ(cur.at(off), (position{0, static_cast<std::uint32_t>(k)})) << k;
  }
}

TEST(lexer, tokens_of_a_line) {
  std::string t = "r: reach_part; // c\n0.25s -> \"a\\\"b\" /* x";
  auto toks = lex(t);
  std::vector<std::string> words;
  for (const auto& k : toks) words.push_back(t.substr(k.begin, k.end - k.begin));
  EXPECT_EQ(words, (std::vector<std::string>{"r", ":", "reach_part", ";", "// c", "0.25", "s", "->",
                                             "\"a\\\"b\"", "/* x"}));
  EXPECT_EQ(toks[5].kind, token_kind::number);
  EXPECT_EQ(toks[9].kind, token_kind::comment);  // unterminated: to the end
}

}  // namespace
}  // namespace maherp::lsp
