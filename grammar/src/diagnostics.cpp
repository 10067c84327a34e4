// Diagnostic collection and rendering as text (source line and caret) or JSON.
#include "maherp/grammar/diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <tuple>
#include <type_traits>

namespace maherp::grammar {

diagnostic& diagnostic_sink::error(std::string code, span where, std::string message) {
  add({severity::error, std::move(code), std::move(message), where, {}});
  return errors_ > error_limit_ ? overflow_ : items_.back();
}

diagnostic& diagnostic_sink::warning(std::string code, span where, std::string message) {
  add({severity::warning, std::move(code), std::move(message), where, {}});
  return items_.back();
}

void diagnostic_sink::add(diagnostic d) {
  if (d.level == severity::error) {
    ++errors_;
    if (errors_ > error_limit_) {
      ++suppressed_;
      overflow_ = std::move(d);
      return;
    }
  } else if (d.level == severity::warning) {
    ++warnings_;
  }
  items_.push_back(std::move(d));
}

std::vector<diagnostic> diagnostic_sink::sorted() const {
  std::vector<diagnostic> out = items_;
  std::stable_sort(out.begin(), out.end(), [](const diagnostic& a, const diagnostic& b) {
    return std::tie(a.where.file, a.where.begin, a.code) < std::tie(b.where.file, b.where.begin, b.code);
  });
  return out;
}

void diagnostic_sink::promote_warnings() {
  for (auto& d : items_) {
    if (d.level == severity::warning) {
      d.level = severity::error;
      ++errors_;
      --warnings_;
    }
  }
}

namespace {

const char* severity_name(severity s) {
  switch (s) {
    case severity::error: return "error";
    case severity::warning: return "warning";
    case severity::note: return "note";
  }
  return "error";
}

// Word-at-a-time tests on 8 bytes (exact as yes/no answers; which byte is not said): a run of
// plain bytes is then checked with one test per 8 bytes instead of a few comparisons per byte.
constexpr std::uint64_t ones = 0x0101010101010101ull, highs = 0x8080808080808080ull;
// Some byte is below n (n <= 128).
constexpr bool has_below(std::uint64_t w, std::uint64_t n) { return ((w - ones * n) & ~w & highs) != 0; }
// Some byte is 0x7f or above: the low 7 bits plus one reach 0x80, or the high bit is set.
constexpr bool has_7f_or_above(std::uint64_t w) { return ((((w & ~highs) + ones) | w) & highs) != 0; }
// Some byte equals c.
constexpr bool has_byte(std::uint64_t w, unsigned char c) { return has_below(w ^ (ones * c), 1); }

// The length of the run of bytes at the start of s that satisfy byte_ok; word_ok(w) is true only
// when all 8 bytes of w do.
template <typename Word_ok, typename Byte_ok>
std::size_t run_length(std::string_view s, Word_ok word_ok, Byte_ok byte_ok) {
  std::size_t i = 0;
  while (i < s.size()) {
    if (i + 8 <= s.size()) {
      std::uint64_t w;
      std::memcpy(&w, s.data() + i, 8);
      if (word_ok(w)) {
        i += 8;
        continue;
      }
    }
    for (const std::size_t stop = std::min(s.size(), i + 8); i < stop; ++i)
      if (!byte_ok(static_cast<unsigned char>(s[i]))) return i;
  }
  return i;
}

// Tab and printable ASCII: what printable() copies as it is.
std::size_t plain_run(std::string_view s) {
  return run_length(
      s, [](std::uint64_t w) { return !has_below(w, 0x20) && !has_7f_or_above(w); },
      [](unsigned char c) { return c == '\t' || (c >= 0x20 && c < 0x7f); });
}

// Makes one source line safe to print: control characters and bytes that are not valid UTF-8
// become '?', so that a binary file cannot send escape sequences to the terminal.
void append_printable(std::string& out, std::string_view line) {
  std::size_t i = 0;
  while (i < line.size()) {
    // A run of printable ASCII is copied whole: messages and source lines are mostly that.
    std::size_t run = i + plain_run(line.substr(i));
    if (run > i) {
      out.append(line.substr(i, run - i));
      i = run;
      continue;
    }
    auto c = static_cast<unsigned char>(line[i]);
    std::size_t len = c >= 0xf0 && c < 0xf5 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
    bool ok = len > 0 && i + len <= line.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(line[i + k]) & 0xc0) == 0x80;
    if (ok && c < 0xf5 && c >= 0xc2) {
      out.append(line.substr(i, len));
      i += len;
    } else {
      // Keep byte columns aligned: one '?' per byte.
      out += '?';
      ++i;
    }
  }
}

std::string printable(std::string_view line) {
  std::string out;
  out.reserve(line.size());
  append_printable(out, line);
  return out;
}

// printable(line).substr(b, e - b) without making the whole line printable: printable() keeps
// the byte count and decides a byte from the UTF-8 sequence it is in (at most 3 bytes before it,
// 3 after), so the scan starts at the nearest byte that begins a sequence and stops 3 bytes past e.
// A very long line with many diagnostics then costs each one its window, not the line.
std::string printable_range(std::string_view line, std::size_t b, std::size_t e) {
  auto continuation = [&](std::size_t i) { return (static_cast<unsigned char>(line[i]) & 0xc0) == 0x80; };
  // A byte that is no continuation byte begins a sequence; so does one with no such byte among
  // the 3 before it (no lead byte can reach it).
  std::size_t s = b;
  for (std::size_t k = b + 1; k-- > (b >= 3 ? b - 3 : 0);) {
    if (k < line.size() && !continuation(k)) {
      s = k;
      break;
    }
  }
  std::string out = printable(line.substr(s, std::min(line.size(), e + 3) - s));
  return out.substr(b - s, e - b);
}

// Padding under `line` (made printable) up to byte column `col` (1-based): tabs are kept, a
// multi-byte character takes one cell.
void append_caret_padding(std::string& out, std::string_view line, std::uint32_t col) {
  std::string_view head = line.substr(0, std::min<std::size_t>(col > 0 ? col - 1 : 0, line.size()));
  std::size_t i = 0;
  while (i < head.size()) {
    // ASCII other than tab: one space each.
    std::size_t run = i + run_length(
                              head.substr(i), [](std::uint64_t w) { return (w & highs) == 0 && !has_byte(w, '\t'); },
                              [](unsigned char c) { return c < 0x80 && c != '\t'; });
    out.append(run - i, ' ');
    i = run;
    if (i == head.size()) break;
    auto c = static_cast<unsigned char>(head[i++]);
    if (c == '\t') out += '\t';
    else if ((c & 0xc0) != 0x80) out += ' ';
  }
}

std::size_t display_width(std::string_view s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xc0) != 0x80;
  return n;
}

constexpr std::size_t max_shown_line = 200;

template <typename... Args>
void append(std::string& out, fmt::format_string<Args...> format, Args&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
}

// Pieces appended one after another: a number in decimal, anything else as text. Cheaper than a
// format string, which is parsed again at every call.
void append_number(std::string& out, std::uint64_t v) {
  char digits[20];
  out.append(digits, std::to_chars(digits, digits + sizeof digits, v).ptr);
}
template <typename... Pieces>
void append_all(std::string& out, const Pieces&... pieces) {
  auto one = [&](const auto& piece) {
    if constexpr (std::is_integral_v<std::decay_t<decltype(piece)>>) append_number(out, piece);
    else out += piece;
  };
  (one(pieces), ...);
}

void render_one(std::string& out, const source_manager& sources, const diagnostic& d) {
  const source_file& f = sources.get(d.where.file);
  position p = f.position_of(d.where.begin);
  append_all(out, f.name(), ":", p.line, ":", p.column, ": ", severity_name(d.level), "[", d.code, "]: ");
  append_printable(out, d.message);
  out += '\n';
  std::string_view raw = f.line_text(p.line);
  std::string line;
  std::uint32_t col = p.column;
  std::string prefix;
  if (raw.size() > max_shown_line) {
    // Show a window around the column of a very long line. The window's ends move back off
    // continuation bytes of the printable line (at most 3 each), so only the bytes from 3 before
    // the first guess to just past the last are made printable.
    std::size_t guess = col > 60 ? col - 60 : 0;
    std::size_t b = guess >= 3 ? guess - 3 : 0;
    std::string near = printable_range(raw, b, std::min(raw.size(), guess + max_shown_line + 1));
    auto continuation = [&](std::size_t i) { return (static_cast<unsigned char>(near[i - b]) & 0xc0) == 0x80; };
    std::size_t from = guess;
    while (from > 0 && continuation(from)) --from;
    std::size_t to = std::min(raw.size(), from + max_shown_line);
    while (to < raw.size() && to > from && continuation(to)) --to;
    std::string window = near.substr(from - b, to - from);
    prefix = from > 0 ? "..." : "";
    line = prefix + window;
    col = static_cast<std::uint32_t>(col - from + prefix.size());
  } else {
    line = printable(raw);
  }
  position e = f.position_of(d.where.end);
  std::size_t width = 1;
  if (e.line == p.line && d.where.end > d.where.begin) {
    std::uint32_t ecol = e.column - (p.column - col);
    std::size_t end_byte = std::min<std::size_t>(ecol - 1, line.size());
    if (end_byte > col - 1) width = display_width(std::string_view(line).substr(col - 1, end_byte - (col - 1)));
  } else if (e.line > p.line && col - 1 < line.size()) {
    width = display_width(std::string_view(line).substr(col - 1));
  }
  width = std::max<std::size_t>(width, 1);
  // The line number right-aligned in 5 columns.
  const std::size_t number_at = out.size();
  append_number(out, p.line);
  if (const std::size_t digits = out.size() - number_at; digits < 5) out.insert(number_at, 5 - digits, ' ');
  out += " | ";
  out += line;
  out += "\n      | ";
  append_caret_padding(out, line, col);
  out.append(width, '^');
  out += '\n';
  for (const auto& n : d.notes) {
    if (n.has_location) {
      const source_file& nf = sources.get(n.where.file);
      position np = nf.position_of(n.where.begin);
      append_all(out, nf.name(), ":", np.line, ":", np.column, ": note: ", n.message, "\n");
    } else {
      append_all(out, f.name(), ": note: ", n.message, "\n");
    }
  }
}

// What json_escape() copies as it is: no control character, quote, backslash or DEL.
std::size_t json_plain_run(std::string_view s) {
  return run_length(
      s,
      [](std::uint64_t w) {
        return !has_below(w, 0x20) && !has_byte(w, '"') && !has_byte(w, '\\') && !has_byte(w, 0x7f);
      },
      [](unsigned char c) { return c >= 0x20 && c != '"' && c != '\\' && c != 0x7f; });
}

void append_json_escaped(std::string& out, std::string_view s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    // A run of characters that need no escape is copied whole.
    std::size_t run = i + json_plain_run(s.substr(i));
    if (run > i) {
      out.append(s.substr(i, run - i));
      i = run - 1;
      continue;
    }
    auto c = static_cast<unsigned char>(s[i]);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) append(out, "\\u{:04x}", c);
        else out += static_cast<char>(c);
    }
  }
}

// json_escape(printable(s)) without the intermediate string when s is plain printable ASCII
// without quotes or backslashes, as messages mostly are.
void append_json_printable(std::string& out, std::string_view s) {
  if (plain_run(s) == s.size() && json_plain_run(s) == s.size()) {
    out.append(s);
    return;
  }
  append_json_escaped(out, printable(s));
}

}  // namespace

void render_text(std::ostream& os, const source_manager& sources, const std::vector<diagnostic>& ds,
                 const render_options& opts) {
  // Built in one buffer and written once: a stream insertion per piece cost more than the text.
  std::string out;
  for (const auto& d : ds) {
    if (opts.errors_only && d.level != severity::error) continue;
    render_one(out, sources, d);
  }
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
}

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  append_json_escaped(out, s);
  return out;
}

namespace {

void json_location(std::string& out, const source_manager& sources, span where) {
  const source_file& f = sources.get(where.file);
  position b = f.position_of(where.begin);
  position e = f.position_of(std::max(where.end, where.begin));
  out += R"("file": ")";
  append_json_printable(out, f.name());
  append_all(out, R"(", "line": )", b.line, R"(, "column": )", b.column, R"(, "end_line": )", e.line,
             R"(, "end_column": )", e.column);
}

}  // namespace

void render_json(std::ostream& os, const source_manager& sources, const std::vector<diagnostic>& ds,
                 const render_options& opts) {
  std::size_t errors = 0, warnings = 0;
  std::string out = "{\"diagnostics\": [";
  bool first = true;
  for (const auto& d : ds) {
    if (d.level == severity::error) ++errors;
    if (d.level == severity::warning) ++warnings;
    if (opts.errors_only && d.level != severity::error) continue;
    out += first ? "\n  " : ",\n  ";
    first = false;
    append_all(out, R"({"severity": ")", severity_name(d.level), R"(", "code": ")", d.code, R"(", "message": ")");
    append_json_printable(out, d.message);
    out += "\", ";
    json_location(out, sources, d.where);
    out += ", \"notes\": [";
    for (std::size_t i = 0; i < d.notes.size(); ++i) {
      const auto& n = d.notes[i];
      out += i ? ", " : "";
      out += R"({"severity": "note", "message": ")";
      append_json_printable(out, n.message);
      out += "\", ";
      json_location(out, sources, n.has_location ? n.where : d.where);
      out += "}";
    }
    out += "]}";
  }
  append_all(out, first ? "" : "\n", R"(], "errors": )", errors, R"(, "warnings": )", warnings, "}\n");
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
}

}  // namespace maherp::grammar
