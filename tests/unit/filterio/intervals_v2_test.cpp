// Intervals version 2: belief blocks per stream and per level, written as version 2 only when
// needed, read back equal; version-1 files still read.
#include <gtest/gtest.h>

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

std::string problems_of(const rt::intervals_read_result& r) {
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
  ASSERT_TRUE(back.file) << problems_of(back);
  EXPECT_EQ(*back.file, f);
  EXPECT_EQ(rt::write_intervals(*back.file), text);
}

TEST(intervals_v2, one_block_without_a_level_stays_version_1) {
  auto f = two_blocks();
  f.belief_sets.resize(1);
  const std::string text = rt::write_intervals(f);
  EXPECT_NE(text.find("\"version\": 1,"), std::string::npos);
  auto back = rt::parse_intervals(text);
  ASSERT_TRUE(back.file) << problems_of(back);
  EXPECT_EQ(*back.file, f);
}

TEST(intervals_v2, a_level_needs_version_2_and_excludes_a_stream) {
  auto f = two_blocks();
  std::string text = rt::write_intervals(f);
  const auto v1 = text.replace(text.find("\"version\": 2"), 12, "\"version\": 1");
  auto r = rt::parse_intervals(v1);
  ASSERT_FALSE(r.file);
  EXPECT_NE(problems_of(r).find("/beliefs/1/level: a beliefs block with a level needs version 2"),
            std::string::npos)
      << problems_of(r);
  f.belief_sets[1].stream = "hand";
  auto both = rt::parse_intervals(rt::write_intervals(f));
  ASSERT_FALSE(both.file);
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
