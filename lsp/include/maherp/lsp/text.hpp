// Positions in a document: byte offsets (the front end's spans) and LSP positions (0-based line,
// UTF-16 code units), and a small lexer shared by completion and semantic tokens.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace maherp::lsp {

struct position {
  std::uint32_t line = 0;
  std::uint32_t character = 0;  // UTF-16 code units
  friend bool operator==(const position&, const position&) = default;
};

// Line starts of a text. A line ends at "\n", "\r\n" or "\r" (the protocol's three terminators).
// Characters count UTF-16 code units: a code point of four UTF-8 bytes is two units, every other
// code point one; a byte that starts no valid UTF-8 sequence counts as one unit.
class line_index {
 public:
  line_index() = default;
  explicit line_index(std::string_view text);

  position to_position(std::uint32_t offset) const;
  // The byte offset of an LSP position; nullopt for a negative position or a line past the last.
  // A character past the end of its line means the line's end (as the protocol says); one inside
  // a UTF-8 sequence or a surrogate pair moves to the end of that code point.
  std::optional<std::uint32_t> to_offset(std::int64_t line, std::int64_t character) const;
  position end() const { return to_position(static_cast<std::uint32_t>(text_.size())); }
  std::size_t lines() const { return starts_.size(); }
  // Byte offset where `line` ends, its terminator excluded.
  std::uint32_t line_end(std::uint32_t line) const;
  std::string_view text() const { return text_; }

 private:
  struct checkpoint {
    std::uint32_t offset;  // a code point boundary
    std::uint32_t units;   // UTF-16 units from its line's start
  };
  // The nearest checkpoint at or before `offset` on `line`, or the line's start.
  checkpoint from(std::uint32_t line, std::uint32_t offset) const;

  std::string_view text_;
  std::vector<std::uint32_t> starts_;
  // About every checkpoint_bytes bytes: so that a position on a very long line costs a walk of
  // at most that many bytes, not one from the line's start.
  static constexpr std::uint32_t checkpoint_bytes = 4096;
  std::vector<checkpoint> checkpoints_;
};

// Positions of increasing offsets in one walk: each step costs the distance moved (on one line)
// instead of the distance from its line's start, so that a document that is one long line
// (10 MB of garbage, say) gets its tokens' positions in linear time.
class position_cursor {
 public:
  explicit position_cursor(const line_index& lines) : lines_(lines) {}
  position at(std::uint32_t offset);

 private:
  const line_index& lines_;
  std::uint32_t offset_ = 0;
  position pos_{};
};

// Length of the UTF-8 sequence starting at text[i] when it is valid, else 1; sets `units` to its
// UTF-16 length.
std::size_t utf8_step(std::string_view text, std::size_t i, std::uint32_t& units);

enum class token_kind { identifier, number, string, comment, punctuation };

struct token {
  token_kind kind = token_kind::punctuation;
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
};

// Splits `text` into identifiers, numbers, strings, comments ('//' to the end of the line and
// '/* ... */', unterminated ones to the end of the text) and one-byte punctuation ("->" is one
// token); whitespace and any other byte are skipped. Never fails.
std::vector<token> lex(std::string_view text);

// The language's words, for completion and highlighting.
bool is_keyword(std::string_view word);
bool is_unit(std::string_view word);
bool is_distribution(std::string_view word);
bool is_relation_name(std::string_view word);  // the 13 long names and `any`
const std::vector<std::string_view>& keywords();
const std::vector<std::string_view>& units();
const std::vector<std::string_view>& distributions();

}  // namespace maherp::lsp
