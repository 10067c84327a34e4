// Derives converse and composition of Allen's relations from endpoints, at compile time.
#include "maherp/allen/relation.hpp"

#include <cctype>

namespace maherp::allen {
namespace {

constexpr std::array<std::string_view, basic_count> long_names = {
    "before", "meets",  "overlaps",      "starts",     "during",   "finishes",   "equals",
    "after",  "met_by", "overlapped_by", "started_by", "contains", "finished_by"};
constexpr std::array<std::string_view, basic_count> short_names = {
    "<", "m", "o", "s", "d", "f", "=", ">", "mi", "oi", "si", "di", "fi"};

// Every configuration of three intervals shows up among intervals with integer endpoints 0..5:
// three intervals have at most six distinct endpoints, and only their order matters.
constexpr int endpoint_values = 6;
constexpr int interval_count = endpoint_values * (endpoint_values - 1) / 2;

// Fills a union sub-table t[a * b_count + b] = a∘b for a < a_count, b < b_count, where a stands
// for the bits a << a_shift and b for b << b_shift. Composition distributes over union, so an
// entry is the union of two smaller ones: splitting off the lowest member of a (or, for a basic
// a, of b). Rows and columns are visited in increasing order, so both parts are already there.
template <std::size_t size>
constexpr void fill_union_table(std::array<std::uint16_t, size>& t, unsigned a_count,
                                unsigned a_shift, unsigned b_count, unsigned b_shift,
                                const algebra_tables& base) {
  for (unsigned a = 0; a < a_count; ++a)
    for (unsigned b = 0; b < b_count; ++b) {
      std::uint16_t v = 0;
      if (a != 0 && b != 0) {
        const unsigned a_rest = a & (a - 1), b_rest = b & (b - 1);
        if (a_rest != 0) {
          v = static_cast<std::uint16_t>(t[a_rest * b_count + b] | t[(a & ~a_rest) * b_count + b]);
        } else {
          const int x = std::countr_zero(a) + static_cast<int>(a_shift);
          const int y = std::countr_zero(b) + static_cast<int>(b_shift);
          v = static_cast<std::uint16_t>(t[a * b_count + b_rest] | base.basic_composition[x][y]);
        }
      }
      t[a * b_count + b] = v;
    }
}

constexpr algebra_tables build() {
  algebra_tables t{};
  struct interval {
    int s, e;
  };
  std::array<interval, interval_count> intervals{};
  std::size_t count = 0;
  for (int s = 0; s < endpoint_values; ++s)
    for (int e = s + 1; e < endpoint_values; ++e) intervals[count++] = {s, e};

  // Converse: i b j  =>  j converse(b) i.
  for (const auto& x : intervals)
    for (const auto& y : intervals) {
      const auto b = static_cast<int>(relation_between(x.s, x.e, y.s, y.e));
      t.basic_converse[b] = static_cast<std::uint8_t>(relation_between(y.s, y.e, x.s, x.e));
    }
  // Composition of basics: b∘c = { rel(x, z) : rel(x, y) = b, rel(y, z) = c }.
  for (const auto& x : intervals)
    for (const auto& y : intervals) {
      const auto b = static_cast<int>(relation_between(x.s, x.e, y.s, y.e));
      for (const auto& z : intervals) {
        const auto c = static_cast<int>(relation_between(y.s, y.e, z.s, z.e));
        t.basic_composition[b][c] = static_cast<std::uint16_t>(
            t.basic_composition[b][c] | 1u << static_cast<int>(relation_between(x.s, x.e, z.s, z.e)));
      }
    }

  fill_union_table(t.ll, 128, 0, 128, 0, t);
  fill_union_table(t.lh, 128, 0, 64, 7, t);
  fill_union_table(t.hl, 64, 7, 128, 0, t);
  fill_union_table(t.hh, 64, 7, 64, 7, t);

  auto converse_of = [&](unsigned bits) {
    std::uint16_t out = 0;
    for (int b = 0; b < basic_count; ++b)
      if ((bits >> b) & 1u) out = static_cast<std::uint16_t>(out | 1u << t.basic_converse[b]);
    return out;
  };
  for (unsigned a = 0; a < 128; ++a) t.converse_low[a] = converse_of(a);
  for (unsigned a = 0; a < 64; ++a) t.converse_high[a] = converse_of(a << 7);
  return t;
}

}  // namespace

// Constant data in the binary: no code runs to build it.
constinit const algebra_tables detail::tables = build();

std::string_view long_name(basic b) {
  return long_names[static_cast<int>(b)];
}
std::string_view short_name(basic b) {
  return short_names[static_cast<int>(b)];
}
std::string_view relation_name(int k) {
  return k >= 0 && k < basic_count ? long_names[static_cast<std::size_t>(k)]
                                   : std::string_view("?");
}

std::optional<basic> parse_basic(std::string_view name) {
  for (int b = 0; b < basic_count; ++b)
    if (name == long_names[b] || name == short_names[b]) return static_cast<basic>(b);
  return std::nullopt;
}

std::string to_string(relation r, name_style style) {
  if (style == name_style::long_names) {
    if (r.is_universal()) return "any";
    if (r.is_empty()) return "none";
  }
  std::string out;
  const std::string_view sep = style == name_style::long_names ? " | " : " ";
  for (basic b : r) {
    if (!out.empty()) out += sep;
    out += style == name_style::long_names ? long_name(b) : short_name(b);
  }
  return out;
}

std::optional<relation> parse_relation(std::string_view text) {
  relation out;
  std::size_t i = 0;
  auto is_sep = [](char c) {
    return c == '|' || c == ',' || std::isspace(static_cast<unsigned char>(c));
  };
  while (i < text.size()) {
    if (is_sep(text[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && !is_sep(text[j])) ++j;
    const auto word = text.substr(i, j - i);
    if (word == "any") {
      out = relation::universal();
    } else if (auto b = parse_basic(word)) {
      out |= *b;
    } else {
      return std::nullopt;
    }
    i = j;
  }
  return out;
}

}  // namespace maherp::allen
