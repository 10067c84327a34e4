// The runtime's names for the interval algebra (tables.hpp) against independent definitions.
#include <gtest/gtest.h>

#include <array>
#include <string_view>

#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {
namespace {

// Converse by its closed form: before..finishes (bits 0..5) swap with after..finished_by
// (bits 7..12); equals (bit 6) is its own converse.
relation_mask converse_by_bits(unsigned r) {
  return static_cast<relation_mask>(((r & 0x3Fu) << 7) | ((r >> 7) & 0x3Fu) | (r & 0x40u));
}

TEST(relation_names, converse_mask_swaps_each_relation_with_its_converse) {
  for (unsigned r = 0; r <= all_relations; ++r)
    EXPECT_EQ(converse_mask(static_cast<relation_mask>(r)), converse_by_bits(r)) << r;
}

// One pair of intervals (half-open sample ranges) per basic relation, in bit order.
struct example {
  std::int64_t s1, e1, s2, e2;
  std::string_view name;
};
constexpr std::array<example, relation_count> examples = {{
    {0, 1, 2, 3, "before"},   {0, 2, 2, 3, "meets"},         {0, 2, 1, 3, "overlaps"},
    {0, 1, 0, 3, "starts"},   {1, 2, 0, 3, "during"},        {1, 3, 0, 3, "finishes"},
    {0, 3, 0, 3, "equals"},   {2, 3, 0, 1, "after"},         {2, 3, 0, 2, "met_by"},
    {1, 3, 0, 2, "overlapped_by"}, {0, 3, 0, 1, "started_by"}, {0, 3, 1, 2, "contains"},
    {0, 3, 1, 3, "finished_by"},
}};

TEST(relation_names, basic_relation_between_and_names) {
  for (int k = 0; k < relation_count; ++k) {
    const auto& x = examples[static_cast<std::size_t>(k)];
    EXPECT_EQ(basic_relation_between(x.s1, x.e1, x.s2, x.e2), k) << x.name;
    EXPECT_EQ(relation_name(k), x.name);
  }
  EXPECT_EQ(relation_name(-1), "?");
  EXPECT_EQ(relation_name(relation_count), "?");
}

TEST(relation_names, swapping_the_intervals_gives_the_converse) {
  for (std::int64_t s1 = 0; s1 < 6; ++s1)
    for (std::int64_t e1 = s1 + 1; e1 < 7; ++e1)
      for (std::int64_t s2 = 0; s2 < 6; ++s2)
        for (std::int64_t e2 = s2 + 1; e2 < 7; ++e2) {
          const int k = basic_relation_between(s1, e1, s2, e2);
          const int c = basic_relation_between(s2, e2, s1, e1);
          EXPECT_EQ(converse_by_bits(1u << k), relation_mask{1} << c);
        }
}

// Nothing is computed at start-up: the relation of two intervals is a constant expression.
static_assert(basic_relation_between(0, 2, 2, 4) == 1);

}  // namespace
}  // namespace maherp::runtime
