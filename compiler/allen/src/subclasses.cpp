// Derives the ORD-Horn, pointisable and convex subclasses from endpoint clauses, and their splits.
#include "maherp/compiler/allen/subclasses.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <bitset>
#include <vector>

namespace maherp::compiler::allen {
namespace {

constexpr int relation_count = 1 << basic_count;

// Endpoint values of one representative ordering per basic relation: [0]=s1 [1]=e1 [2]=s2 [3]=e2.
std::array<std::array<int, 4>, basic_count> representatives() {
  std::array<std::array<int, 4>, basic_count> out{};
  for (int s1 = 0; s1 < 4; ++s1)
    for (int e1 = s1 + 1; e1 < 4; ++e1)
      for (int s2 = 0; s2 < 4; ++s2)
        for (int e2 = s2 + 1; e2 < 4; ++e2)
          out[static_cast<int>(relation_between(s1, e1, s2, e2))] = {s1, e1, s2, e2};
  return out;
}

// A literal on endpoints x, y: x <= y, x = y, x != y or x < y. Its satisfaction set over basics.
enum class op { le, eq, ne, lt };
std::uint16_t literal_mask(op o, int x, int y) {
  static const auto reps = representatives();
  std::uint16_t mask = 0;
  for (int b = 0; b < basic_count; ++b) {
    const int vx = reps[b][x], vy = reps[b][y];
    const bool holds = o == op::le   ? vx <= vy
                       : o == op::eq ? vx == vy
                       : o == op::ne ? vx != vy
                                     : vx < vy;
    if (holds) mask |= static_cast<std::uint16_t>(1u << b);
  }
  return mask;
}

// Members of the class defined by clause satisfaction sets `clauses`: R is a member iff R equals
// the intersection of all clause sets that contain R, that is, iff R is the intersection of some
// clause sets (the universal relation being the intersection of none). So the members are the
// closure of {universal} under intersection with a clause, found by a worklist in
// O(members · clauses) rather than by testing all 8192 relations. The empty relation is always a
// member (the empty clause, or contradictory literals, define it).
std::bitset<relation_count> members_of(std::vector<std::uint16_t> clauses) {
  std::sort(clauses.begin(), clauses.end());
  clauses.erase(std::unique(clauses.begin(), clauses.end()), clauses.end());
  std::bitset<relation_count> out;
  out.set(0);
  out.set(relation::all_bits);
  std::vector<std::uint16_t> work{relation::all_bits};
  while (!work.empty()) {
    const std::uint16_t r = work.back();
    work.pop_back();
    for (auto c : clauses) {
      const auto m = static_cast<std::uint16_t>(r & c & relation::all_bits);
      if (!out.test(m)) {
        out.set(m);
        work.push_back(m);
      }
    }
  }
  return out;
}

struct class_tables {
  std::bitset<relation_count> ord_horn, pointisable, convex;
};

// The splits of one class: offsets into `pieces`, per relation.
struct split_table {
  std::vector<std::uint32_t> offset;
  std::vector<relation> pieces;
};

// A cover of r by the fewest maximal class members contained in r (exhaustive over combinations of
// the maximal members), ordered by decreasing size.
void build_splits(const std::bitset<relation_count>& members, std::vector<std::uint32_t>& offset,
                  std::vector<relation>& pieces) {
  // The members, larger first (ties in numeric order), so that the members inside a relation
  // come out in that order too.
  std::vector<std::uint16_t> list;
  for (unsigned r = 0; r < relation_count; ++r)
    if (members.test(r)) list.push_back(static_cast<std::uint16_t>(r));
  std::stable_sort(list.begin(), list.end(), [](std::uint16_t x, std::uint16_t y) {
    return std::popcount(x) > std::popcount(y);
  });
  offset.assign(relation_count + 1, 0);
  pieces.clear();
  std::vector<std::uint16_t> inside, maximal, chosen;
  for (unsigned r = 0; r < relation_count; ++r) {
    offset[r] = static_cast<std::uint32_t>(pieces.size());
    if (members.test(r)) {
      if (r != 0) pieces.push_back(relation{static_cast<std::uint16_t>(r)});
      continue;
    }
    inside.clear();
    for (auto c : list)
      if (c != 0 && (c & r) == c) inside.push_back(c);
    // Larger members first (the order of `list`): a member is maximal iff no maximal member found
    // before contains it (every proper superset inside r lies within some maximal member, and is
    // larger).
    maximal.clear();
    for (auto c : inside) {
      bool is_max = true;
      for (auto d : maximal)
        if ((d & c) == c) {
          is_max = false;
          break;
        }
      if (is_max) maximal.push_back(c);
    }
    std::sort(maximal.begin(), maximal.end());
    // Smallest number of pieces first; among covers of that size the least overlap (smallest sum of
    // sizes), then the first in enumeration order.
    chosen.clear();
    std::vector<std::uint16_t> current;
    int best_sum = 1 << 30;
    // Iterative deepening on the number of pieces; each level covers the lowest uncovered basic
    // relation with some maximal member containing it (every cover has one such member).
    for (std::size_t k = 1; chosen.empty(); ++k) {
      auto search = [&](auto&& self, unsigned covered, int sum) -> void {
        if (covered == r) {
          if (sum < best_sum) {
            best_sum = sum;
            chosen = current;
          }
          return;
        }
        if (current.size() == k) return;
        const unsigned lowest = (r & ~covered) & (~(r & ~covered) + 1);
        for (auto q : maximal) {
          if (!(q & lowest)) continue;
          current.push_back(q);
          self(self, covered | q, sum + std::popcount(static_cast<unsigned>(q)));
          current.pop_back();
        }
      };
      search(search, 0u, 0);
    }
    std::stable_sort(chosen.begin(), chosen.end(), [](std::uint16_t x, std::uint16_t y) {
      return std::popcount(x) > std::popcount(y);
    });
    for (auto c : chosen) pieces.push_back(relation{c});
  }
  offset[relation_count] = static_cast<std::uint32_t>(pieces.size());
}

class_tables build() {
  class_tables t;
  std::vector<std::uint16_t> ord_horn, pointisable, convex;
  // The 12 ordered endpoint pairs and 6 unordered ones (x < y by index).
  std::vector<std::uint16_t> positives;  // x <= y (ordered), x = y
  std::vector<std::uint16_t> negatives;  // x != y
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y) {
      if (x == y) continue;
      positives.push_back(literal_mask(op::le, x, y));
      convex.push_back(literal_mask(op::lt, x, y));
      if (x < y) {
        positives.push_back(literal_mask(op::eq, x, y));
        negatives.push_back(literal_mask(op::ne, x, y));
      }
    }
  for (auto p : positives) {
    pointisable.push_back(p);
    convex.push_back(p);
  }
  for (auto q : negatives) pointisable.push_back(q);
  // ORD-Horn clauses: any subset of the != literals, plus at most one positive literal.
  for (unsigned subset = 0; subset < (1u << negatives.size()); ++subset) {
    std::uint16_t base = 0;
    for (std::size_t k = 0; k < negatives.size(); ++k)
      if ((subset >> k) & 1u) base |= negatives[k];
    ord_horn.push_back(base);
    for (auto p : positives) ord_horn.push_back(static_cast<std::uint16_t>(base | p));
  }
  t.ord_horn = members_of(ord_horn);
  t.pointisable = members_of(pointisable);
  t.convex = members_of(convex);
  return t;
}

const class_tables& tables() {
  static const class_tables t = build();
  return t;
}

split_table build_split_table(split_class c) {
  std::bitset<relation_count> members;
  switch (c) {
    case split_class::ord_horn:
      members = tables().ord_horn;
      break;
    case split_class::convex:
      members = tables().convex;
      break;
    case split_class::basic:
      members.set(0);
      for (int b = 0; b < basic_count; ++b) members.set(1u << b);
      break;
  }
  split_table t;
  build_splits(members, t.offset, t.pieces);
  return t;
}

// Each class's splits are built on first use (most runs only need ORD-Horn's).
const split_table& split_tables(split_class c) {
  switch (c) {
    case split_class::convex: {
      static const split_table t = build_split_table(split_class::convex);
      return t;
    }
    case split_class::basic: {
      static const split_table t = build_split_table(split_class::basic);
      return t;
    }
    case split_class::ord_horn:
      break;
  }
  static const split_table t = build_split_table(split_class::ord_horn);
  return t;
}

}  // namespace

bool is_ord_horn(relation r) {
  return tables().ord_horn.test(r.bits());
}
bool is_pointisable(relation r) {
  return tables().pointisable.test(r.bits());
}
bool is_convex(relation r) {
  return tables().convex.test(r.bits());
}

bool is_in(split_class c, relation r) {
  switch (c) {
    case split_class::ord_horn:
      return is_ord_horn(r);
    case split_class::convex:
      return is_convex(r);
    case split_class::basic:
      return r.size() <= 1;
  }
  return false;
}

std::span<const relation> split(split_class c, relation r) {
  const auto& t = split_tables(c);
  const auto begin = t.offset[r.bits()], end = t.offset[r.bits() + 1u];
  return {t.pieces.data() + begin, end - begin};
}

}  // namespace maherp::compiler::allen
