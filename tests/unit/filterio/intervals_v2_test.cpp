// Intervals version 2: belief blocks per stream and per level, written as version 2 only when
// needed, read back equal; version-1 files still read.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstring>
#include <limits>
#include <random>

#include "maherp/runtime/intervals.hpp"

namespace rt = maherp::runtime;

namespace {

rt::intervals_file two_blocks() {
  rt::intervals_file f;
  f.task = "small";
  f.dt = 0.1;
  f.labels = std::vector<std::string>{"a", "b", "K"};
  f.tracks.push_back({"inferred",
                      {{"a", 0, "hand", 0, 2, 0.9}, {"b", 0, "hand", 2, 3, 0.5},
                       {"K", 1, std::nullopt, 0, 3, 0.7}}});
  rt::beliefs s{"inferred", "hand", {"a", "b", "(ended)"}, 0, {0.9, 0.1, 0, 0.2, 0.8, 0, 0, 0.5, 0.5}};
  rt::beliefs l{"inferred", std::nullopt, {"K", "(none)"}, 0, {0.7, 0.3, 0.6, 0.4, 0.75, 0.25}};
  l.level = 1;
  f.belief_sets = {s, l};
  return f;
}

std::string problems_of(const rt::result<rt::intervals_file>& r) {
  std::string out;
  for (const auto& p : r.problems) out += p.location + ": " + p.reason + "\n";
  return out;
}

}  // namespace

TEST(intervals_v2, blocks_round_trip_as_version_2) {
  const auto f = two_blocks();
  EXPECT_TRUE(rt::validate_intervals(f).empty());
  const std::string text = rt::write_intervals(f);
  EXPECT_NE(text.find("\"version\": 2,"), std::string::npos);
  EXPECT_NE(text.find("\"level\": 1,"), std::string::npos);
  auto back = rt::parse_intervals(text);
  ASSERT_TRUE(back.value) << problems_of(back);
  EXPECT_EQ(*back.value, f);
  EXPECT_EQ(rt::write_intervals(*back.value), text);
}

TEST(intervals_v2, one_block_without_a_level_stays_version_1) {
  auto f = two_blocks();
  f.belief_sets.resize(1);
  const std::string text = rt::write_intervals(f);
  EXPECT_NE(text.find("\"version\": 1,"), std::string::npos);
  auto back = rt::parse_intervals(text);
  ASSERT_TRUE(back.value) << problems_of(back);
  EXPECT_EQ(*back.value, f);
}

TEST(intervals_v2, a_level_needs_version_2_and_excludes_a_stream) {
  auto f = two_blocks();
  std::string text = rt::write_intervals(f);
  const auto v1 = text.replace(text.find("\"version\": 2"), 12, "\"version\": 1");
  auto r = rt::parse_intervals(v1);
  ASSERT_FALSE(r.value);
  EXPECT_NE(problems_of(r).find("/beliefs/1/level: a beliefs block with a level needs version 2"),
            std::string::npos)
      << problems_of(r);
  f.belief_sets[1].stream = "hand";
  auto both = rt::parse_intervals(rt::write_intervals(f));
  ASSERT_FALSE(both.value);
  EXPECT_NE(problems_of(both).find("a stream or a level, not both"), std::string::npos);
}

TEST(intervals_v2, a_level_block_needs_a_column_per_composite_and_rows_summing_to_one) {
  auto f = two_blocks();
  f.belief_sets[1].labels = {"(none)", "b"};
  auto p = rt::validate_intervals(f);
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p.front().reason.find("level-1 label 'K' of track 'inferred' has no column"),
            std::string::npos)
      << p.front().reason;
  f = two_blocks();
  f.belief_sets[1].values[1] = 0.2;
  p = rt::validate_intervals(f);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.front().location, "/beliefs/1/values/0");
  // The reserved column of one kind of block is not a label of the other.
  f = two_blocks();
  f.belief_sets[0].labels[2] = "(none)";
  p = rt::validate_intervals(f);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p.front().reason.find("'(none)' is not in the file's \"labels\" list"),
            std::string::npos);
}

TEST(intervals_v2, two_blocks_for_one_level_are_refused) {
  auto f = two_blocks();
  f.belief_sets.push_back(f.belief_sets[1]);
  auto p = rt::validate_intervals(f);
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p.front().reason.find("a second beliefs entry for track 'inferred' and level 1"),
            std::string::npos);
}

// The belief rows are written without a json value per number: every number must read as
// nlohmann's dump of it (shortest round trip, ".0" on whole numbers, "null" where not finite),
// over special values and random bit patterns of every exponent.
TEST(intervals_v2, belief_numbers_are_written_as_nlohmann_dumps_them) {
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                -1.0,
                                0.5,
                                0.1,
                                1.0 / 3.0,
                                1e-300,
                                5e-324,
                                2.2250738585072014e-308,
                                -1.7976931348623157e308,
                                1e15,
                                1e16,
                                123456789012345680000.0,
                                1e-5,
                                1e-4,
                                0.9999999999999999,
                                std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity()};
  std::mt19937_64 rng(5);
  while (values.size() < 3000) {
    const std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    values.push_back(x);
  }
  rt::intervals_file f;
  f.task = "numbers";
  f.dt = 0.1;
  f.tracks.push_back({"inferred", {}});
  f.belief_sets.push_back({"inferred", "hand", {"a", "b", "c", "d", "e"}, 0, values});
  const std::string text = rt::write_intervals(f);
  // The rows, in order: each "[x, y, ...]" line after "values".
  std::vector<std::string> rows;
  std::size_t at = text.find("\"values\": [");
  ASSERT_NE(at, std::string::npos);
  at = text.find('\n', at);
  while (at != std::string::npos && at + 1 < text.size()) {
    const std::size_t end = text.find('\n', at + 1);
    const std::string line =
        text.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
    const std::size_t open = line.find_first_not_of(' ');
    if (open == std::string::npos || line[open] != '[') break;
    rows.push_back(line.substr(open + 1, line.rfind(']') - open - 1));
    at = end;
  }
  ASSERT_EQ(rows.size(), values.size() / 5);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::string expected;
    for (std::size_t c = 0; c < 5; ++c) {
      if (c) expected += ", ";
      expected += nlohmann::json(values[r * 5 + c]).dump();
    }
    EXPECT_EQ(rows[r], expected) << "row " << r;
  }
}
