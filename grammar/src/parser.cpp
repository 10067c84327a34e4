// The parser: PEGTL control that builds nodes, records comments and recovers from errors.
#include "maherp/grammar/parser.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cstring>
#include <map>
#include <optional>
#include <type_traits>

#include "builders.hpp"
#include "errors.hpp"
#include "rules.hpp"

namespace maherp::grammar {
namespace {

namespace p = tao::pegtl;

struct stop_parsing {
  std::uint32_t offset = 0;
};

struct parse_state {
  const source_file& src;
  diagnostic_sink& sink;
  const char* base;
  std::vector<build::value> values;
  struct mark {
    std::size_t values;
    std::uint32_t begin;
  };
  std::vector<mark> marks;
  // Where the last whitespace run began and ended: a node's span stops before trailing space.
  std::uint32_t ws_begin = 0, ws_end = 0;
  std::map<std::uint32_t, ast::comment> comments;
  std::size_t syntax_errors = 0;

  struct saved {
    std::size_t values, marks;
  };
  saved checkpoint() const { return {values.size(), marks.size()}; }
  void restore(saved s) {
    values.resize(s.values);
    marks.resize(s.marks);
  }

  std::uint32_t offset(const char* at) const { return static_cast<std::uint32_t>(at - base); }

  // The span of the offending token at `off`: an identifier or number, else one character.
  span token_at(std::uint32_t off) const {
    const std::string& t = src.text();
    std::uint32_t e = off;
    auto word = [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '.'; };
    while (e < t.size() && word(static_cast<unsigned char>(t[e]))) ++e;
    if (e == off && off < t.size()) {
      // One whole UTF-8 character.
      ++e;
      while (e < t.size() && (static_cast<unsigned char>(t[e]) & 0xc0) == 0x80) ++e;
    }
    return {src.id(), off, e};
  }

  const void* last_rule = nullptr;
  std::size_t last_offset = static_cast<std::size_t>(-1);

  // A syntax error that rules::unknown<E> recorded for the enclosing rules::guarded<>.
  std::optional<rules::syntax_failure> pending = std::nullopt;
  template <typename E, typename Input>
  void fail_with(const Input& in) {
    constexpr const errors::entry& e = errors::error_for<E>;
    static_assert(e.message != nullptr, "every unknown<> point of the grammar needs an entry in errors.hpp");
    pending = rules::syntax_failure{&e, e.code, e.message, offset(in.current())};
  }

  void report(const rules::syntax_failure& f) {
    // Several open blocks at the end of the file fail at the same place for the same reason.
    if (f.rule_id == last_rule && f.offset == last_offset) return;
    last_rule = f.rule_id;
    last_offset = f.offset;
    auto off = static_cast<std::uint32_t>(f.offset);
    span where = token_at(off);
    // A missing closer is reported just after the previous token, where it belongs.
    bool closer = f.rule_id == &errors::error_for<rules::semi> || f.rule_id == &errors::error_for<rules::rparen> ||
                  f.rule_id == &errors::error_for<rules::rbracket>;
    if (closer && ws_end == off && ws_begin < off) where = {src.id(), ws_begin, ws_begin};
    std::string message = f.message;
    if (off < src.text().size() && static_cast<unsigned char>(src.text()[off]) >= 0x80) {
      message = "unexpected character '" + src.text().substr(off, where.end - off) +
                "': names are made of ASCII letters, digits and '_' (" + message + ")";
    }
    if (off >= src.text().size()) {
      message += " (reached the end of the file)";
      where = {src.id(), off, off};
    }
    sink.error(f.code, where, message);
    if (++syntax_errors >= max_syntax_errors) throw stop_parsing{off};
  }

  // Skips the rest of a broken declaration: to the next ';' (consumed) or to a '}' of the
  // enclosing block (not consumed); a balanced { ... } block is skipped whole.
  template <typename Input>
  void resynchronise(Input& in);
};


// Whether matching Rule can leave AST values behind: it or a rule below it has a builder. Only
// such rules (and ws, comment, which record spans) need the control's bookkeeping; the rest -- the
// lexical rules, tried at every character -- are matched without start/success/failure calls.
template <typename Rule>
constexpr bool builds();
template <typename... Rules>
constexpr bool any_builds(p::type_list<Rules...>) {
  return (builds<Rules>() || ...);
}
template <typename Rule>
constexpr bool builds() {
  return build::builder<Rule>::enabled || any_builds(typename Rule::subs_t{});
}

template <typename Rule>
struct control : p::normal<Rule> {
  static constexpr bool enable = p::normal<Rule>::enable && (std::is_same_v<Rule, rules::ws> ||
                                                            std::is_same_v<Rule, rules::comment> || builds<Rule>());

  template <typename Input>
  static void start(const Input& in, parse_state& st) {
    if constexpr (std::is_same_v<Rule, rules::ws>) {
      st.ws_begin = st.offset(in.current());
    }
    st.marks.push_back({st.values.size(), st.offset(in.current())});
  }

  template <typename Input>
  static void success(const Input& in, parse_state& st) {
    auto m = st.marks.back();
    st.marks.pop_back();
    std::uint32_t here = st.offset(in.current());
    if constexpr (std::is_same_v<Rule, rules::ws>) {
      st.ws_end = here;
    } else if constexpr (std::is_same_v<Rule, rules::comment>) {
      std::string_view text(st.base + m.begin, here - m.begin);
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
      auto [it, fresh] = st.comments.try_emplace(
          m.begin, ast::comment{std::string(text), {st.src.id(), m.begin, static_cast<std::uint32_t>(m.begin + text.size())}});
      if (fresh && text.starts_with("/*") && (text.size() < 4 || !text.ends_with("*/"))) {
        st.sink.error("E0003", {st.src.id(), m.begin, m.begin + 2},
                      "unterminated comment: '/*' is never closed with '*/'");
      }
    } else if constexpr (build::builder<Rule>::enabled) {
      std::uint32_t end = (st.ws_end == here && st.ws_begin >= m.begin) ? st.ws_begin : here;
      build::node n{std::string_view(st.base + m.begin, here - m.begin), span{st.src.id(), m.begin, end},
                    std::span<build::value>(st.values).subspan(m.values)};
      build::value v = [&] {
        try {
          return build::builder<Rule>::make(n);
        } catch (const build::internal_error& e) {
          throw build::internal_error(std::string(e.what()) + " in " + std::string(p::demangle<Rule>()));
        }
      }();
      st.values.resize(m.values);
      st.values.push_back(std::move(v));
    }
  }

  template <typename Input>
  static void failure(const Input&, parse_state& st) {
    auto m = st.marks.back();
    st.marks.pop_back();
    st.values.resize(m.values);
  }

  template <typename Input>
  [[noreturn]] static void raise(const Input& in, parse_state& st) {
    constexpr const errors::entry& e = errors::error_for<Rule>;
    static_assert(e.message != nullptr, "every must<> point of the grammar needs an entry in errors.hpp");
    throw rules::syntax_failure{&e, e.code, e.message, st.offset(in.current())};
  }
};

// Whether the line starting at `i` begins with a keyword that starts a declaration.
bool starts_declaration(const std::string& t, std::size_t i) {
  while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\r')) ++i;
  std::size_t e = i;
  while (e < t.size() && (std::isalnum(static_cast<unsigned char>(t[e])) || t[e] == '_')) ++e;
  static constexpr std::string_view starters[] = {"sampling", "streams",   "observation", "relation",
                                                  "level",    "admissible", "transitions", "predictors",
                                                  "label",    "composite", "composition", "initial",
                                                  "motion",   "classifier"};
  std::string_view word(t.data() + i, e - i);
  for (auto s : starters)
    if (word == s) return true;
  return false;
}

template <typename Input>
void parse_state::resynchronise(Input& in) {
    const std::string& t = src.text();
    std::size_t i = offset(in.current());
    int depth = 0;
    while (i < t.size()) {
      char c = t[i];
      if (c == '/' && i + 1 < t.size() && t[i + 1] == '/') {
        while (i < t.size() && t[i] != '\n') ++i;
        continue;
      }
      if (c == '/' && i + 1 < t.size() && t[i + 1] == '*') {
        std::size_t e = t.find("*/", i + 2);
        i = e == std::string::npos ? t.size() : e + 2;
        continue;
      }
      if (c == '"') {
        ++i;
        while (i < t.size() && t[i] != '"' && t[i] != '\n') i += (t[i] == '\\' && i + 1 < t.size()) ? 2 : 1;
        if (i < t.size() && t[i] == '"') ++i;
        continue;
      }
      // A missing ';' at the end of a line: the next line that starts with a declaration keyword
      // begins the next declaration, which is then checked too.
      if (c == '\n' && depth == 0 && starts_declaration(t, i + 1)) break;
      if (c == '{') ++depth;
      if (c == '}') {
        if (depth == 0) break;
        if (--depth == 0) {
          ++i;
          break;
        }
      }
      ++i;
      if (c == ';' && depth == 0) break;
    }
    in.bump(i - offset(in.current()));
    // Whitespace and comments up to the next declaration.
    p::parse<rules::ws, p::nothing, control>(in, *this);
  }


void check_utf8(const source_file& src, diagnostic_sink& sink) {
  const std::string& t = src.text();
  std::size_t i = 0;
  while (i < t.size()) {
    // Eight ASCII bytes at a time: most files are all ASCII.
    if (std::uint64_t w; i + 8 <= t.size() && (std::memcpy(&w, t.data() + i, 8), (w & 0x8080808080808080ull) == 0)) {
      i += 8;
      continue;
    }
    auto c = static_cast<unsigned char>(t[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = (c >= 0xc2 && c < 0xe0) ? 2 : (c >= 0xe0 && c < 0xf0) ? 3 : (c >= 0xf0 && c < 0xf5) ? 4 : 0;
    bool ok = len > 0 && i + len <= t.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(t[i + k]) & 0xc0) == 0x80;
    if (ok && len == 3) {
      auto c1 = static_cast<unsigned char>(t[i + 1]);
      ok = !(c == 0xe0 && c1 < 0xa0) && !(c == 0xed && c1 >= 0xa0);
    }
    if (ok && len == 4) {
      auto c1 = static_cast<unsigned char>(t[i + 1]);
      ok = !(c == 0xf0 && c1 < 0x90) && !(c == 0xf4 && c1 >= 0x90);
    }
    if (!ok) {
      auto off = static_cast<std::uint32_t>(i);
      sink.error("E0006", {src.id(), off, off + 1},
                 fmt::format("the file is not valid UTF-8: byte 0x{:02x} cannot appear here; save the file as UTF-8", c));
      return;  // one report is enough: the rest of the file is likely in the same encoding
    }
    i += len;
  }
}

}  // namespace

ast::file parse(const source_file& src, diagnostic_sink& sink) {
  ast::file out;
  check_utf8(src, sink);
  parse_state st{src, sink, src.text().data(), {}, {}, 0, 0, {}, 0};
  p::memory_input<p::tracking_mode::lazy> in(src.text().data(), src.text().size(), src.name());
  try {
    p::parse<rules::file, p::nothing, control>(in, st);
    if (!in.empty()) {
      auto off = st.offset(in.current());
      sink.error("E0005", st.token_at(off),
                 "unexpected text after the task's closing '}': a file holds exactly one task");
    }
  } catch (const rules::syntax_failure& f) {
    try {
      st.report(f);
    } catch (const stop_parsing& stop) {
      sink.error("E0007", {src.id(), stop.offset, stop.offset},
                 fmt::format("too many syntax errors ({}); stopped parsing here", max_syntax_errors));
    }
  } catch (const stop_parsing& stop) {
    sink.error("E0007", {src.id(), stop.offset, stop.offset},
               fmt::format("too many syntax errors ({}); stopped parsing here", max_syntax_errors));
  }
  for (auto& v : st.values) {
    if (auto* t = std::get_if<ast::task>(&v)) out.root = std::move(*t);
  }
  for (auto& [off, c] : st.comments) out.comments.push_back(std::move(c));
  return out;
}

}  // namespace maherp::grammar
