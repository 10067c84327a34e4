// Diagnostics rendering: the source line shown under a message, long lines, escaping.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "maherp/grammar/diagnostics.hpp"
#include "maherp/grammar/source.hpp"

namespace g = maherp::grammar;

namespace {

// The documented rule, byte by byte: tab and printable ASCII stay, a complete UTF-8 sequence
// with a lead byte in [0xc2, 0xf5) stays, every other byte becomes one '?'.
std::string reference_printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    auto c = static_cast<unsigned char>(s[i]);
    if (c == '\t' || (c >= 0x20 && c < 0x7f)) {
      out += s[i++];
      continue;
    }
    std::size_t len = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : 2;
    bool ok = c >= 0xc2 && c < 0xf5 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) & 0xc0) == 0x80;
    if (ok) {
      out += s.substr(i, len);
      i += len;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

bool continuation(char c) { return (static_cast<unsigned char>(c) & 0xc0) == 0x80; }

// The whole line made printable, then, when longer than 200 bytes, the 200 bytes from 60 before
// the column, both ends moved back to a character boundary, after "..." unless at the start.
std::string reference_shown(const std::string& line, std::size_t col) {
  std::string l = reference_printable(line);
  if (l.size() <= 200) return l;
  std::size_t from = col > 60 ? col - 60 : 0;
  while (from > 0 && continuation(l[from])) --from;
  std::size_t to = std::min(l.size(), from + 200);
  while (to < l.size() && to > from && continuation(l[to])) --to;
  return (from > 0 ? "..." : "") + l.substr(from, to - from);
}

// Renders one error at [begin, end) of the second line of "x\n" + line + "\n" and returns the
// text after "    2 | " of the source line and the caret line after "      | ".
std::pair<std::string, std::string> shown(const std::string& line, std::uint32_t begin, std::uint32_t end) {
  g::source_manager sources;
  const auto& f = sources.add("t.task", "x\n" + line + "\n");
  g::diagnostic_sink sink;
  sink.error("E0001", {f.id(), begin + 2, end + 2}, "message");
  std::ostringstream os;
  g::render_text(os, sources, sink.sorted());
  std::istringstream is(os.str());
  std::string head, source, caret;
  std::getline(is, head);
  std::getline(is, source);
  std::getline(is, caret);
  EXPECT_EQ(source.substr(0, 8), "    2 | ");
  EXPECT_EQ(caret.substr(0, 8), "      | ");
  return {source.substr(8), caret.substr(8)};
}

}  // namespace

TEST(render, long_ascii_line_shows_a_window_with_the_caret_under_the_column) {
  std::string line;
  for (int i = 0; i < 400; ++i) line += static_cast<char>('a' + i % 26);
  // Error at byte 150 (column 151), three bytes wide: the window starts at byte 91.
  auto [source, caret] = shown(line, 150, 153);
  EXPECT_EQ(source, "..." + line.substr(91, 200));
  EXPECT_EQ(caret, std::string(3 + 150 - 91, ' ') + "^^^");
}

TEST(render, short_line_is_shown_whole_with_unprintable_bytes_replaced) {
  // The error covers the euro sign (bytes 7 to 9) and the space after it.
  auto [source, caret] = shown(std::string("ab\x1b[2Jc\xe2\x82\xac d\xff"), 7, 11);
  EXPECT_EQ(source, "ab?[2Jc\xe2\x82\xac d?");
  EXPECT_EQ(caret, std::string(7, ' ') + "^^");  // the euro sign takes one cell
}

// Long lines of mixed bytes, the error anywhere on them: the shown window is the window of the
// whole line made printable, also where the window's ends fall inside or next to broken UTF-8.
TEST(render, long_line_window_matches_the_whole_line_made_printable) {
  const std::string pieces[] = {"a", "b", " ", "\t", "\x01", "\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x98\x80",
                                "\x80", "\xbf", "\xc0", "\xe2\x82", "\xf0\x9f", "\xf8", "\xed\xa0\x80", "\x7f"};
  std::mt19937 rng(7);
  for (int round = 0; round < 400; ++round) {
    std::string line;
    std::size_t want = 150 + rng() % 500;
    while (line.size() < want) line += pieces[rng() % std::size(pieces)];
    auto begin = static_cast<std::uint32_t>(rng() % line.size());
    auto end = static_cast<std::uint32_t>(std::min<std::size_t>(line.size(), begin + rng() % 8));
    auto [source, caret] = shown(line, begin, end);
    ASSERT_EQ(source, reference_shown(line, begin + 1)) << "round " << round << " at byte " << begin;
    EXPECT_NE(caret.find('^'), std::string::npos);
  }
}

TEST(render, json_escapes_quotes_backslashes_and_control_characters) {
  g::source_manager sources;
  const auto& f = sources.add("t.task", "x\n");
  g::diagnostic_sink sink;
  sink.error("E0001", {f.id(), 0, 1}, "say \"a\\b\"\tthen\x01 end \xc3\xa9");
  std::ostringstream os;
  g::render_json(os, sources, sink.sorted());
  EXPECT_NE(os.str().find(R"("message": "say \"a\\b\"\tthen? end )" "\xc3\xa9" R"(")"), std::string::npos) << os.str();
}

// The word-at-a-time scans must agree with the byte-by-byte rule on every byte value and at every
// alignment: messages of random bytes, also around the 8-byte words' edges, rendered as JSON and
// as text, against the documented rules applied byte by byte.
TEST(render, messages_of_any_bytes_are_escaped_as_the_byte_rules_say) {
  auto reference_json = [](const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
      if (c == '"') out += "\\\"";
      else if (c == '\\') out += "\\\\";
      else if (c == '\n') out += "\\n";
      else if (c == '\t') out += "\\t";
      else if (c == '\r') out += "\\r";
      else if (c < 0x20 || c == 0x7f) {
        const char* hex = "0123456789abcdef";
        out += "\\u00";
        out += hex[c >> 4];
        out += hex[c & 15];
      } else out += static_cast<char>(c);
    }
    return out;
  };
  std::mt19937 rng(11);
  for (int round = 0; round < 2000; ++round) {
    std::string message;
    const std::size_t length = rng() % 40;
    for (std::size_t k = 0; k < length; ++k) {
      // Mostly plain letters, so that whole plain words occur, with any byte now and then.
      message += rng() % 4 ? static_cast<char>('a' + rng() % 26) : static_cast<char>(rng() % 256);
    }
    g::source_manager sources;
    const auto& f = sources.add("t.task", "x\n");
    g::diagnostic_sink sink;
    sink.error("E0001", {f.id(), 0, 1}, message);
    std::ostringstream json, text;
    g::render_json(json, sources, sink.sorted());
    g::render_text(text, sources, sink.sorted());
    const std::string shown = reference_printable(message);
    const std::string want_json = R"("message": ")" + reference_json(shown) + R"(", "file": "t.task", )";
    ASSERT_NE(json.str().find(want_json), std::string::npos) << "round " << round << ": " << json.str();
    ASSERT_EQ(text.str().substr(0, text.str().find('\n')), "t.task:1:1: error[E0001]: " + shown) << "round " << round;
    ASSERT_EQ(g::json_escape(message), reference_json(message)) << "round " << round;
  }
}
