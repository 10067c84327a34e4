// Semantic tokens: every word, number, string and comment with its role, resolved names first.
#include <algorithm>

#include "maherp/lsp/features.hpp"

namespace maherp::lsp {

using nlohmann::json;

namespace {

// Indices into the legend's token types.
enum token_type : int {
  tt_keyword,
  tt_type,
  tt_class,
  tt_variable,
  tt_property,
  tt_namespace,
  tt_enum_member,
  tt_number,
  tt_string,
  tt_comment,
  tt_operator,
  tt_function,
  tt_parameter,
  tt_event
};
const char* const type_names[] = {"keyword",   "type",       "class",     "variable", "property",
                                  "namespace", "enumMember", "number",    "string",   "comment",
                                  "operator",  "function",   "parameter", "event"};
constexpr int mod_declaration = 1;

int type_of(symbol_kind k) {
  switch (k) {
    case symbol_kind::task:
      return tt_namespace;
    case symbol_kind::stream:
      return tt_variable;
    case symbol_kind::relation_set:
      return tt_enum_member;
    case symbol_kind::level:
      return tt_namespace;
    case symbol_kind::label:
      return tt_event;
    case symbol_kind::composite:
      return tt_class;
    case symbol_kind::slot:
      return tt_property;
  }
  return tt_variable;
}

}  // namespace

json semantic_tokens_legend() {
  json types = json::array();
  for (const char* t : type_names) types.push_back(t);
  return {{"tokenTypes", types}, {"tokenModifiers", {"declaration"}}};
}

json semantic_tokens(const document_analysis& a) {
  const std::string& text = a.text();
  auto toks = lex(text);
  std::vector<std::uint32_t> data;
  std::uint32_t prev_line = 0, prev_char = 0;
  position_cursor cursor(a.lines);
  auto emit = [&](std::uint32_t begin, std::uint32_t end, int type, int mods) {
    // A token spans one line: a block comment is emitted line by line.
    while (begin < end) {
      position p = cursor.at(begin);
      std::uint32_t line_end = std::min(end, a.lines.line_end(p.line));
      position q = cursor.at(line_end);
      if (q.character > p.character) {
        data.push_back(p.line - prev_line);
        data.push_back(p.line == prev_line ? p.character - prev_char : p.character);
        data.push_back(q.character - p.character);
        data.push_back(static_cast<std::uint32_t>(type));
        data.push_back(static_cast<std::uint32_t>(mods));
        prev_line = p.line;
        prev_char = p.character;
      }
      if (p.line + 1 >= a.lines.lines()) break;
      auto next = a.lines.to_offset(p.line + 1, 0);
      if (!next || *next <= begin) break;
      begin = *next;
    }
  };
  std::size_t oi = 0;
  const auto& occ = a.occurrences;
  for (std::size_t i = 0; i < toks.size(); ++i) {
    const token& t = toks[i];
    switch (t.kind) {
      case token_kind::comment:
        emit(t.begin, t.end, tt_comment, 0);
        continue;
      case token_kind::string:
        emit(t.begin, t.end, tt_string, 0);
        continue;
      case token_kind::number:
        emit(t.begin, t.end, tt_number, 0);
        continue;
      case token_kind::punctuation: {
        char c = text[t.begin];
        if (c == '|' || c == ':' || c == '=' || c == '-' || c == '/')
          emit(t.begin, t.end, tt_operator, 0);
        continue;
      }
      case token_kind::identifier:
        break;
    }
    while (oi < occ.size() && occ[oi].where.begin < t.begin) ++oi;
    if (oi < occ.size() && occ[oi].where.begin == t.begin && occ[oi].where.end == t.end) {
      emit(t.begin, t.end, type_of(occ[oi].kind), occ[oi].definition ? mod_declaration : 0);
      continue;
    }
    std::string_view w = std::string_view(text).substr(t.begin, t.end - t.begin);
    const bool after_number = i > 0 && toks[i - 1].kind == token_kind::number;
    const bool before_paren = i + 1 < toks.size() && text[toks[i + 1].begin] == '(';
    if (after_number && is_unit(w))
      emit(t.begin, t.end, tt_type, 0);
    else if (is_relation_name(w))
      emit(t.begin, t.end, tt_enum_member, 0);
    else if (w == "mean" || w == "sd")
      emit(t.begin, t.end, tt_parameter, 0);
    else if (is_distribution(w) && before_paren)
      emit(t.begin, t.end, tt_function, 0);
    else if (is_keyword(w))
      emit(t.begin, t.end, tt_keyword, 0);
  }
  return {{"data", std::move(data)}};
}

}  // namespace maherp::lsp
