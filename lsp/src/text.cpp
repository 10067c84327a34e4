// Byte offsets to LSP positions (UTF-16 code units) and back; the lexer for completion and tokens.
#include "maherp/lsp/text.hpp"

#include <algorithm>

namespace maherp::lsp {

std::size_t utf8_step(std::string_view text, std::size_t i, std::uint32_t& units) {
  auto c = static_cast<unsigned char>(text[i]);
  units = 1;
  if (c < 0x80) return 1;
  std::size_t len = c >= 0xf0 && c < 0xf5   ? 4
                    : c >= 0xe0 && c < 0xf0 ? 3
                    : c >= 0xc2 && c < 0xe0 ? 2
                                            : 0;
  if (len == 0 || i + len > text.size()) return 1;
  for (std::size_t k = 1; k < len; ++k)
    if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return 1;
  if (len == 4) units = 2;  // outside the basic multilingual plane: a surrogate pair
  return len;
}

line_index::line_index(std::string_view text) : text_(text) {
  starts_.push_back(0);
  std::uint32_t units = 0;
  std::size_t next_checkpoint = checkpoint_bytes;
  std::size_t i = 0;
  while (i < text.size()) {
    if (i >= next_checkpoint) {
      checkpoints_.push_back({static_cast<std::uint32_t>(i), units});
      next_checkpoint = i + checkpoint_bytes;
    }
    if (text[i] == '\n' || text[i] == '\r') {
      if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      ++i;
      starts_.push_back(static_cast<std::uint32_t>(i));
      units = 0;
      continue;
    }
    std::uint32_t u = 0;
    i += utf8_step(text, i, u);
    units += u;
  }
}

line_index::checkpoint line_index::from(std::uint32_t line, std::uint32_t offset) const {
  auto it = std::upper_bound(checkpoints_.begin(), checkpoints_.end(), offset,
                             [](std::uint32_t o, const checkpoint& c) { return o < c.offset; });
  if (it != checkpoints_.begin() && std::prev(it)->offset >= starts_[line]) return *std::prev(it);
  return {starts_[line], 0};
}

std::uint32_t line_index::line_end(std::uint32_t line) const {
  std::uint32_t end =
      line + 1 < starts_.size() ? starts_[line + 1] : static_cast<std::uint32_t>(text_.size());
  std::uint32_t begin = starts_[line];
  if (end > begin && text_[end - 1] == '\n') --end;
  if (end > begin && text_[end - 1] == '\r') --end;
  return end;
}

position line_index::to_position(std::uint32_t offset) const {
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(text_.size()));
  auto it = std::upper_bound(starts_.begin(), starts_.end(), offset);
  auto line = static_cast<std::uint32_t>(it - starts_.begin() - 1);
  std::uint32_t end = line_end(line);
  auto [start, units] = from(line, std::min(offset, end));
  std::size_t i = start;
  while (i < offset && i < end) {
    std::uint32_t u = 0;
    i += utf8_step(text_, i, u);
    units += u;
  }
  return {line, units};
}

std::optional<std::uint32_t> line_index::to_offset(std::int64_t line,
                                                   std::int64_t character) const {
  if (line < 0 || character < 0 || line >= static_cast<std::int64_t>(starts_.size()))
    return std::nullopt;
  auto l = static_cast<std::uint32_t>(line);
  std::uint32_t end = line_end(l);
  std::size_t i = starts_[l];
  std::int64_t units = 0;
  while (i < end && units < character) {
    std::uint32_t u = 0;
    i += utf8_step(text_, i, u);
    units += u;
  }
  return static_cast<std::uint32_t>(std::min<std::size_t>(i, end));
}

position position_cursor::at(std::uint32_t offset) {
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(lines_.text().size()));
  const std::uint32_t line_end = lines_.line_end(pos_.line);
  const bool same_line =
      offset >= offset_ && (offset <= line_end || pos_.line + 1 >= lines_.lines());
  if (!same_line) {
    pos_ = lines_.to_position(offset);
    offset_ = offset;
    return pos_;
  }
  std::string_view t = lines_.text();
  std::size_t i = offset_;
  while (i < offset && i < line_end) {
    std::uint32_t u = 0;
    i += utf8_step(t, i, u);
    pos_.character += u;
  }
  offset_ = static_cast<std::uint32_t>(std::max<std::size_t>(i, offset));
  return pos_;
}

namespace {

bool ident_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool ident_char(char c) {
  return ident_start(c) || (c >= '0' && c <= '9');
}
bool digit(char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

std::vector<token> lex(std::string_view t) {
  std::vector<token> out;
  std::size_t i = 0;
  const std::size_t n = t.size();
  auto push = [&](token_kind k, std::size_t b, std::size_t e) {
    out.push_back({k, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)});
  };
  while (i < n) {
    char c = t[i];
    if (c == '/' && i + 1 < n && t[i + 1] == '/') {
      std::size_t e = i;
      while (e < n && t[e] != '\n' && t[e] != '\r') ++e;
      push(token_kind::comment, i, e);
      i = e;
    } else if (c == '/' && i + 1 < n && t[i + 1] == '*') {
      auto close = t.find("*/", i + 2);
      std::size_t e = close == std::string_view::npos ? n : close + 2;
      push(token_kind::comment, i, e);
      i = e;
    } else if (c == '"') {
      std::size_t e = i + 1;
      while (e < n && t[e] != '"' && t[e] != '\n' && t[e] != '\r')
        e += (t[e] == '\\' && e + 1 < n) ? 2 : 1;
      if (e < n && t[e] == '"') ++e;
      e = std::min(e, n);
      push(token_kind::string, i, e);
      i = e;
    } else if (ident_start(c)) {
      std::size_t e = i + 1;
      while (e < n && ident_char(t[e])) ++e;
      push(token_kind::identifier, i, e);
      i = e;
    } else if (digit(c) || (c == '.' && i + 1 < n && digit(t[i + 1]))) {
      std::size_t e = i;
      while (e < n && digit(t[e])) ++e;
      if (e < n && t[e] == '.') {
        ++e;
        while (e < n && digit(t[e])) ++e;
      }
      if (e < n && (t[e] == 'e' || t[e] == 'E')) {
        std::size_t x = e + 1;
        if (x < n && (t[x] == '+' || t[x] == '-')) ++x;
        if (x < n && digit(t[x])) {
          while (x < n && digit(t[x])) ++x;
          e = x;
        }
      }
      push(token_kind::number, i, e);
      i = e;
    } else if (c == '-' && i + 1 < n && t[i + 1] == '>') {
      push(token_kind::punctuation, i, i + 2);
      i += 2;
    } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' ||
               static_cast<unsigned char>(c) >= 0x80 || static_cast<unsigned char>(c) < 0x20) {
      ++i;
    } else {
      push(token_kind::punctuation, i, i + 1);
      ++i;
    }
  }
  return out;
}

namespace {

const std::vector<std::string_view> keyword_list = {
    "task",       "sampling",   "streams",    "observation", "in",         "relation",
    "level",      "label",      "composite",  "composition", "admissible", "transitions",
    "predictors", "motion",     "classifier", "for",         "on",         "duration",
    "within",     "confidence", "initial",    "same",        "other",      "stream",
    "window",     "horizon",    "end",        "mean",        "sd"};
const std::vector<std::string_view> unit_list = {"s", "ms", "samples", "Hz"};
const std::vector<std::string_view> distribution_list = {"normal",    "gamma",   "lognormal",
                                                         "geometric", "uniform", "exactly"};
const std::vector<std::string_view> relation_list = {
    "before", "meets",  "overlaps",      "starts",     "during",   "finishes",    "equals",
    "after",  "met_by", "overlapped_by", "started_by", "contains", "finished_by", "any"};

bool in(const std::vector<std::string_view>& v, std::string_view w) {
  return std::find(v.begin(), v.end(), w) != v.end();
}

}  // namespace

bool is_keyword(std::string_view w) {
  return in(keyword_list, w);
}
bool is_unit(std::string_view w) {
  return in(unit_list, w);
}
bool is_distribution(std::string_view w) {
  return in(distribution_list, w);
}
bool is_relation_name(std::string_view w) {
  return in(relation_list, w);
}
const std::vector<std::string_view>& keywords() {
  return keyword_list;
}
const std::vector<std::string_view>& units() {
  return unit_list;
}
const std::vector<std::string_view>& distributions() {
  return distribution_list;
}

}  // namespace maherp::lsp
