// Diagnostic collection and rendering as text (source line and caret) or JSON.
#include "maherp/grammar/diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>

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

// Makes one source line safe to print: control characters and bytes that are not valid UTF-8
// become '?', so that a binary file cannot send escape sequences to the terminal.
std::string printable(std::string_view line) {
  std::string out;
  out.reserve(line.size());
  std::size_t i = 0;
  auto plain = [&](std::size_t k) {
    auto c = static_cast<unsigned char>(line[k]);
    return c == '\t' || (c >= 0x20 && c < 0x7f);
  };
  while (i < line.size()) {
    // A run of printable ASCII is copied whole: messages and source lines are mostly that.
    std::size_t run = i;
    while (run < line.size() && plain(run)) ++run;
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

// Padding under `line` up to byte column `col` (1-based): tabs are kept, a multi-byte character
// takes one cell.
std::string caret_padding(std::string_view line, std::uint32_t col) {
  std::string pad;
  for (std::uint32_t i = 0; i + 1 < col && i < line.size(); ++i) {
    auto c = static_cast<unsigned char>(line[i]);
    if (c == '\t') pad += '\t';
    else if ((c & 0xc0) != 0x80) pad += ' ';
  }
  return pad;
}

std::size_t display_width(std::string_view s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xc0) != 0x80;
  return n;
}

constexpr std::size_t max_shown_line = 200;

void render_one(std::ostream& os, const source_manager& sources, const diagnostic& d) {
  const source_file& f = sources.get(d.where.file);
  position p = f.position_of(d.where.begin);
  os << fmt::format("{}:{}:{}: {}[{}]: {}\n", f.name(), p.line, p.column, severity_name(d.level), d.code,
                    printable(d.message));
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
  os << fmt::format("{:>5} | {}\n", p.line, line);
  os << "      | " << caret_padding(line, col) << std::string(width, '^') << "\n";
  for (const auto& n : d.notes) {
    if (n.has_location) {
      const source_file& nf = sources.get(n.where.file);
      position np = nf.position_of(n.where.begin);
      os << fmt::format("{}:{}:{}: note: {}\n", nf.name(), np.line, np.column, n.message);
    } else {
      os << fmt::format("{}: note: {}\n", f.name(), n.message);
    }
  }
}

}  // namespace

void render_text(std::ostream& os, const source_manager& sources, const std::vector<diagnostic>& ds,
                 const render_options& opts) {
  for (const auto& d : ds) {
    if (opts.errors_only && d.level != severity::error) continue;
    render_one(os, sources, d);
  }
}

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  for (std::size_t i = 0; i < s.size(); ++i) {
    // A run of characters that need no escape is copied whole.
    std::size_t run = i;
    while (run < s.size() && static_cast<unsigned char>(s[run]) >= 0x20 && s[run] != '"' && s[run] != '\\' &&
           s[run] != 0x7f)
      ++run;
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
        if (c < 0x20 || c == 0x7f) out += fmt::format("\\u{:04x}", c);
        else out += static_cast<char>(c);
    }
  }
  return out;
}

namespace {

void json_location(std::ostream& os, const source_manager& sources, span where) {
  const source_file& f = sources.get(where.file);
  position b = f.position_of(where.begin);
  position e = f.position_of(std::max(where.end, where.begin));
  os << fmt::format(R"("file": "{}", "line": {}, "column": {}, "end_line": {}, "end_column": {})",
                    json_escape(printable(f.name())), b.line, b.column, e.line, e.column);
}

}  // namespace

void render_json(std::ostream& os, const source_manager& sources, const std::vector<diagnostic>& ds,
                 const render_options& opts) {
  std::size_t errors = 0, warnings = 0;
  os << "{\"diagnostics\": [";
  bool first = true;
  for (const auto& d : ds) {
    if (d.level == severity::error) ++errors;
    if (d.level == severity::warning) ++warnings;
    if (opts.errors_only && d.level != severity::error) continue;
    os << (first ? "\n  " : ",\n  ");
    first = false;
    os << fmt::format(R"({{"severity": "{}", "code": "{}", "message": "{}", )", severity_name(d.level), d.code,
                      json_escape(printable(d.message)));
    json_location(os, sources, d.where);
    os << ", \"notes\": [";
    for (std::size_t i = 0; i < d.notes.size(); ++i) {
      const auto& n = d.notes[i];
      os << (i ? ", " : "") << fmt::format(R"({{"severity": "note", "message": "{}", )",
                                           json_escape(printable(n.message)));
      json_location(os, sources, n.has_location ? n.where : d.where);
      os << "}";
    }
    os << "]}";
  }
  os << fmt::format("{}], \"errors\": {}, \"warnings\": {}}}\n", first ? "" : "\n", errors, warnings);
}

}  // namespace maherp::grammar
