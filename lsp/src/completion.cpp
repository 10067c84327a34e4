// Completion: what may come next at the cursor, from the enclosing block and the statement so far
// (read with the lexer, so that it works in text that does not parse yet).
#include <algorithm>
#include <set>

#include "maherp/lsp/features.hpp"

namespace maherp::lsp {

using nlohmann::json;

namespace {

// LSP CompletionItemKind values.
enum : int {
  ck_function = 3,
  ck_field = 5,
  ck_variable = 6,
  ck_class = 7,
  ck_module = 9,
  ck_property = 10,
  ck_unit = 11,
  ck_keyword = 14,
  ck_enum_member = 20,
  ck_event = 23
};

struct collector {
  std::string prefix;
  json items = json::array();
  std::set<std::string> seen;
  void add(const std::string& label, int kind, const std::string& detail = {}) {
    if (label.compare(0, prefix.size(), prefix) != 0 || !seen.insert(label).second) return;
    json item = {{"label", label}, {"kind", kind}};
    if (!detail.empty()) item["detail"] = detail;
    items.push_back(std::move(item));
  }
};

}  // namespace

json completion(const document_analysis& a, std::uint32_t offset) {
  const std::string& text = a.text();
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(text.size()));
  auto toks = lex(std::string_view(text).substr(0, offset));
  collector out;
  // A word touching the cursor is the prefix being typed, not context.
  if (!toks.empty() && toks.back().kind == token_kind::identifier && toks.back().end == offset) {
    out.prefix = text.substr(toks.back().begin, toks.back().end - toks.back().begin);
    toks.pop_back();
  }
  if (!toks.empty() && toks.back().kind == token_kind::comment && toks.back().end >= offset) {
    // Inside a comment (a line comment runs to the cursor): nothing to complete.
    auto c = std::string_view(text).substr(toks.back().begin, 2);
    if (c == "//" || toks.back().end == offset)
      return {{"isIncomplete", false}, {"items", json::array()}};
  }
  auto word = [&](const token& t) {
    return std::string_view(text).substr(t.begin, t.end - t.begin);
  };

  // The enclosing blocks and the statement so far.
  std::vector<std::string> blocks;
  std::vector<token> stmt;
  std::string composite;  // the innermost composite's name
  for (const auto& t : toks) {
    if (t.kind == token_kind::comment) continue;
    std::string_view w = word(t);
    if (t.kind == token_kind::punctuation && w == "{") {
      std::string kind = stmt.empty() ? "block" : std::string(word(stmt.front()));
      if (kind == "composite" && stmt.size() >= 2) composite = std::string(word(stmt[1]));
      blocks.push_back(kind);
      stmt.clear();
    } else if (t.kind == token_kind::punctuation && w == "}") {
      if (!blocks.empty()) blocks.pop_back();
      stmt.clear();
    } else if (t.kind == token_kind::punctuation && w == ";") {
      stmt.clear();
    } else {
      stmt.push_back(t);
    }
  }
  const std::string block = blocks.empty() ? "" : blocks.back();
  const std::string first = stmt.empty() ? "" : std::string(word(stmt.front()));
  const std::string last = stmt.empty() ? "" : std::string(word(stmt.back()));
  const bool last_is_number = !stmt.empty() && stmt.back().kind == token_kind::number;
  auto has = [&](std::string_view w) {
    return std::any_of(stmt.begin(), stmt.end(), [&](const token& t) { return word(t) == w; });
  };

  auto keywords = [&](std::initializer_list<const char*> ws) {
    for (const char* w : ws) out.add(w, ck_keyword);
  };
  auto relations = [&] {
    for (int k = 0; k < allen::basic_count; ++k)
      out.add(std::string(allen::long_name(static_cast<allen::basic>(k))), ck_enum_member,
              "relation");
    out.add("any", ck_enum_member, "every relation");
    for (const auto& o : a.occurrences)
      if (o.definition && o.kind == symbol_kind::relation_set)
        out.add(o.name, ck_enum_member, "relation set");
  };
  auto labels = [&](bool composites) {
    for (const auto& o : a.occurrences) {
      if (!o.definition) continue;
      if (o.kind == symbol_kind::label) out.add(o.name, ck_event, "label");
      if (composites && o.kind == symbol_kind::composite) out.add(o.name, ck_class, "composite");
    }
  };
  auto streams = [&] {
    for (const auto& o : a.occurrences)
      if (o.definition && o.kind == symbol_kind::stream) out.add(o.name, ck_module, "stream");
  };
  auto slots = [&] {
    const std::string p = "slot:" + composite + ":";
    for (const auto& o : a.occurrences)
      if (o.definition && o.kind == symbol_kind::slot && o.key.compare(0, p.size(), p) == 0)
        out.add(o.name, ck_field, "slot");
  };
  auto units = [&](bool rate) {
    for (auto u : lsp::units())
      if (rate || u != "Hz") out.add(std::string(u), ck_unit, "unit");
  };
  auto distribution_part = [&] {
    // Inside `duration ...`: the distributions, their parameter words, `within`.
    int depth = 0;
    for (const auto& t : stmt) {
      if (word(t) == "(") ++depth;
      if (word(t) == ")") --depth;
    }
    if (depth > 0) {
      if (last == "(" || last == ",") keywords({"mean", "sd"});
      return;
    }
    if (last == "duration") {
      for (auto d : lsp::distributions()) out.add(std::string(d), ck_function, "distribution");
      keywords({"within"});
    } else if (last == ")") {
      keywords({"within"});
    }
  };

  if (last_is_number && block != "transitions") {
    units(first == "sampling");
  } else if (block.empty()) {
    keywords({"task"});
  } else if (block == "task") {
    if (stmt.empty()) {
      keywords({"sampling", "streams", "observation", "relation", "level", "admissible",
                "transitions", "predictors"});
    } else if (first == "transitions") {
      if (last == "on")
        streams();
      else if (stmt.size() == 1)
        keywords({"on"});
    } else if (first == "relation" && has("=")) {
      relations();
    } else if (first == "observation" && stmt.size() >= 2 && last != ",") {
      keywords({"in"});
    }
  } else if (block == "level") {
    if (stmt.empty()) {
      keywords({"label", "composite", "composition"});
    } else if (first == "label") {
      if (last == "on")
        streams();
      else if (has("duration"))
        distribution_part();
      else if (has("on"))
        keywords({"duration"});
      else if (last != ",")
        keywords({"on"});
    }
  } else if (block == "composite") {
    if (stmt.empty()) {
      slots();
      keywords({"duration"});
    } else if (first == "duration") {
      distribution_part();
    } else if (has(":")) {
      if (last == ":" || last == "|") labels(true);
    } else if (last == "|" || stmt.size() == 1) {
      relations();
    } else {
      slots();
    }
  } else if (block == "composition" || block == "admissible") {
    if (stmt.empty()) {
      labels(block == "composition");
      if (block == "admissible") keywords({"same", "other"});
    } else if (last == "same" || last == "other") {
      keywords({"stream"});
    } else if (last == ",") {
      labels(block == "composition");
    } else if (last == ":" || last == "|") {
      relations();
    } else if (has(":") && !has("confidence")) {
      keywords({"confidence"});
    }
  } else if (block == "transitions") {
    if (stmt.empty()) {
      keywords({"initial"});
      labels(false);
    } else if (last == ":" || last == "->" || last == "|") {
      labels(false);
      keywords({"end"});
    }
  } else if (block == "predictors") {
    if (stmt.empty()) {
      keywords({"motion", "classifier"});
    } else if (last == "for" || last == ",") {
      labels(true);
    } else if (stmt.back().kind == token_kind::string) {
      keywords({"for"});
    } else if (has("for")) {
      keywords({"window", "horizon"});
    }
  }
  return {{"isIncomplete", false}, {"items", std::move(out.items)}};
}

}  // namespace maherp::lsp
