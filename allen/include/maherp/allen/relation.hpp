// Allen's interval algebra: a relation is a set of the 13 basic relations, stored as 13 bits.
//
// Bit k of a relation stands for the basic relation numbered k, in the order of the interfaces
// spec (the runtime tables use the same numbering):
//   0 before  1 meets  2 overlaps  3 starts  4 during  5 finishes  6 equals
//   7 after   8 met_by 9 overlapped_by 10 started_by 11 contains 12 finished_by
//
// Converse and composition are not typed in: they are derived at compile time from the endpoint
// semantics of section 1 of the language spec (see relation.cpp), and unions are composed by table
// lookup in constant time (four lookups into sub-tables indexed by the 7 low and the 6 high bits
// of both arguments). The same operations exist on plain masks (`mask`, std::uint16_t), the form
// the runtime tables store.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace maherp::allen {

// The 13 basic relations, numbered as their bits.
enum class basic : std::uint8_t {
  before = 0,
  meets = 1,
  overlaps = 2,
  starts = 3,
  during = 4,
  finishes = 5,
  equals = 6,
  after = 7,
  met_by = 8,
  overlapped_by = 9,
  started_by = 10,
  contains = 11,
  finished_by = 12,
};

inline constexpr int basic_count = 13;

// A relation as a plain 13-bit mask: bit k = basic relation k.
using mask = std::uint16_t;
inline constexpr mask all_mask = (1u << basic_count) - 1;  // 0x1FFF
inline constexpr mask equals_mask = mask{1} << static_cast<int>(basic::equals);

// A set of basic relations (a disjunction): the relation that may hold from interval i to j.
class relation {
 public:
  static constexpr std::uint16_t all_bits = all_mask;

  constexpr relation() = default;
  // Bits above bit 12 are dropped.
  constexpr explicit relation(std::uint16_t bits)
      : bits_(static_cast<std::uint16_t>(bits & all_bits)) {}
  constexpr relation(basic b)
      : bits_(static_cast<std::uint16_t>(1u << static_cast<int>(b))) {}  // NOLINT

  static constexpr relation empty() { return relation{}; }
  static constexpr relation universal() { return relation{all_bits}; }

  constexpr std::uint16_t bits() const { return bits_; }
  constexpr bool is_empty() const { return bits_ == 0; }
  constexpr bool is_universal() const { return bits_ == all_bits; }
  // Exactly one basic relation.
  constexpr bool is_basic() const { return bits_ != 0 && (bits_ & (bits_ - 1)) == 0; }
  // Number of basic relations in the set.
  constexpr int size() const { return std::popcount(bits_); }
  constexpr bool contains(basic b) const { return (bits_ >> static_cast<int>(b)) & 1u; }
  // True when every basic relation of `other` is in this one.
  constexpr bool includes(relation other) const { return (other.bits_ & ~bits_) == 0; }
  // The lowest-numbered basic relation; only for a non-empty relation.
  constexpr basic first() const { return static_cast<basic>(std::countr_zero(bits_)); }

  friend constexpr relation operator|(relation a, relation b) {
    return relation{static_cast<std::uint16_t>(a.bits_ | b.bits_)};
  }
  friend constexpr relation operator&(relation a, relation b) {
    return relation{static_cast<std::uint16_t>(a.bits_ & b.bits_)};
  }
  // Complement within the 13 basic relations.
  friend constexpr relation operator~(relation a) {
    return relation{static_cast<std::uint16_t>(~a.bits_)};
  }
  constexpr relation& operator|=(relation o) {
    bits_ |= o.bits_;
    return *this;
  }
  constexpr relation& operator&=(relation o) {
    bits_ &= o.bits_;
    return *this;
  }
  friend constexpr bool operator==(relation, relation) = default;

  // Iterates the basic relations of the set in bit order: `for (basic b : r) ...`.
  class iterator {
   public:
    constexpr explicit iterator(std::uint16_t rest) : rest_(rest) {}
    constexpr basic operator*() const { return static_cast<basic>(std::countr_zero(rest_)); }
    constexpr iterator& operator++() {
      rest_ = static_cast<std::uint16_t>(rest_ & (rest_ - 1));
      return *this;
    }
    friend constexpr bool operator==(iterator, iterator) = default;

   private:
    std::uint16_t rest_;
  };
  constexpr iterator begin() const { return iterator{bits_}; }
  constexpr iterator end() const { return iterator{0}; }

 private:
  std::uint16_t bits_ = 0;
};

// The derived tables, computed at compile time (constant data: nothing runs at start-up or at
// first use).
struct algebra_tables {
  // converse of a union = converse_low[bits 0..6] | converse_high[bits 7..12]
  std::array<std::uint16_t, 128> converse_low;
  std::array<std::uint16_t, 64> converse_high;
  // composition of unions a∘b = ll[a_lo][b_lo] | lh[a_lo][b_hi] | hl[a_hi][b_lo] | hh[a_hi][b_hi]
  // where x_lo = bits 0..6 (index 0..127) and x_hi = bits 7..12 (index 0..63).
  std::array<std::uint16_t, 128 * 128> ll;
  std::array<std::uint16_t, 128 * 64> lh;
  std::array<std::uint16_t, 64 * 128> hl;
  std::array<std::uint16_t, 64 * 64> hh;
  // Composition of two basic relations, as derived from endpoints (the seed of the tables above).
  std::array<std::array<std::uint16_t, basic_count>, basic_count> basic_composition;
  std::array<std::uint8_t, basic_count> basic_converse;
};

namespace detail {
extern const algebra_tables tables;  // defined, constant-initialised, in relation.cpp
}

inline const algebra_tables& algebra() { return detail::tables; }

// converse(r) = { b' : b in r }, where i b j iff j b' i.
inline mask converse_mask(mask r) {
  const auto& t = algebra();
  return static_cast<mask>(t.converse_low[r & 0x7Fu] | t.converse_high[(r & all_mask) >> 7]);
}
inline relation converse(relation r) { return relation{converse_mask(r.bits())}; }

// Composition r∘q: the relations possible from i to k when i r j and j q k. Constant time.
inline mask compose_mask(mask r, mask q) {
  const auto& t = algebra();
  r &= all_mask;
  q &= all_mask;
  const unsigned rl = r & 0x7Fu, rh = r >> 7u, ql = q & 0x7Fu, qh = q >> 7u;
  return static_cast<mask>(t.ll[rl * 128 + ql] | t.lh[rl * 64 + qh] | t.hl[rh * 128 + ql] |
                           t.hh[rh * 64 + qh]);
}
inline relation compose(relation r, relation q) {
  return relation{compose_mask(r.bits(), q.bits())};
}

// The relation between two concrete intervals [s1, e1] and [s2, e2] (s1 < e1, s2 < e2), decided on
// their endpoints as in section 1 of the language spec (consecutive segments meet). Works for any
// ordered number type.
template <class T>
constexpr basic relation_between(T s1, T e1, T s2, T e2) {
  if (e1 < s2) return basic::before;
  if (e2 < s1) return basic::after;
  if (e1 == s2) return basic::meets;
  if (e2 == s1) return basic::met_by;
  if (s1 == s2 && e1 == e2) return basic::equals;
  if (s1 == s2) return e1 < e2 ? basic::starts : basic::started_by;
  if (e1 == e2) return s1 > s2 ? basic::finishes : basic::finished_by;
  if (s1 < s2) return e1 < e2 ? basic::overlaps : basic::contains;
  return e1 < e2 ? basic::during : basic::overlapped_by;  // s2 < s1
}
// The same as a bit number 0..12, on sample times.
constexpr int basic_relation_between(std::int64_t s1, std::int64_t e1, std::int64_t s2,
                                     std::int64_t e2) {
  return static_cast<int>(relation_between(s1, e1, s2, e2));
}

// Names. Long names are the language's (`before`, `met_by`, ...); short names are those of the
// plain CSP format (`<`, `>`, `m`, `mi`, `o`, `oi`, `s`, `si`, `d`, `di`, `f`, `fi`, `=`).
std::string_view long_name(basic b);
std::string_view short_name(basic b);
// The long name of basic relation k (0..12); "?" for any other k.
std::string_view relation_name(int k);
// Accepts a long or a short name; nullopt for anything else.
std::optional<basic> parse_basic(std::string_view name);

enum class name_style { long_names, short_names };
// Long style: "before | meets", "any" for the universal relation, "none" for the empty one.
// Short style: "< m" (members separated by one space, empty string for the empty relation).
std::string to_string(relation r, name_style style = name_style::long_names);
// Parses members separated by '|', ',' or blanks, long or short names, "any" = universal;
// an empty or blank text is the empty relation. nullopt on an unknown name.
std::optional<relation> parse_relation(std::string_view text);

}  // namespace maherp::allen
