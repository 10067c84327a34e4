// A frozen, hand-written intervals file (docs/intervals.md) read field by field, so that a writer
// and reader wrong in the same way cannot pass by round trips alone.
#include <gtest/gtest.h>

#include <string>

#include "maherp/runtime/intervals.hpp"

namespace maherp::runtime {
namespace {

TEST(frozen_intervals, hand_written_file_reads_as_documented) {
  const auto r =
      read_intervals_file(std::string(MAHERP_SOURCE_DIR) + "/tests/unit/timeline/frozen/frozen.intervals.json");
  ASSERT_TRUE(r.value) << (r.problems.empty()
                               ? ""
                               : r.problems[0].location + ": " + r.problems[0].reason);
  const intervals_file& f = *r.value;
  EXPECT_EQ(f.task, "frozen");
  EXPECT_EQ(f.dt, 0.04);
  ASSERT_TRUE(f.labels);
  EXPECT_EQ(*f.labels, (std::vector<std::string>{"reach", "grasp", "hold", "give"}));
  ASSERT_EQ(f.tracks.size(), 2u);
  EXPECT_EQ(f.tracks[1].name, "empty");
  EXPECT_TRUE(f.tracks[1].intervals.empty());
  const auto& iv = f.tracks[0].intervals;
  ASSERT_EQ(iv.size(), 5u);
  EXPECT_EQ(iv[0], (interval{"reach", 0, "right", 0, 25, 1.0}));  // confidence absent: 1
  EXPECT_EQ(iv[1], (interval{"grasp", 0, "right", 25, 40, 0.75}));
  EXPECT_EQ(iv[2].end, std::int64_t{1} << 40);  // the largest end allowed, exactly
  EXPECT_EQ(iv[2].stream, "left");
  EXPECT_EQ(iv[3], (interval{"give", 1, std::nullopt, 0, 40, 1.0}));  // "stream": null
  EXPECT_EQ(iv[4], (interval{"give", 1, std::nullopt, 10, 12, 0.0}));  // stream absent
  ASSERT_EQ(f.belief_sets.size(), 2u);
  const auto& b = f.belief_sets[0];
  EXPECT_EQ(b.track, "truth");
  EXPECT_EQ(b.stream, "right");
  EXPECT_EQ(b.labels, (std::vector<std::string>{"reach", "grasp"}));
  EXPECT_EQ(b.start, 24);
  EXPECT_EQ(b.rows(), 3u);
  EXPECT_EQ(b.end(), 27);
  EXPECT_EQ(b.values, (std::vector<double>{0.9, 0.1, 0.333, 0.667, 0, 1}));  // row-major
  EXPECT_EQ(b.at(1, 1), 0.667);
  EXPECT_EQ(f.belief_sets[1].labels, std::vector<std::string>{"hold"});
  // The label order is the `labels` list: give is colour 3 although it appears after reach.
  EXPECT_EQ(label_order(f), (std::vector<std::string>{"reach", "grasp", "hold", "give"}));

  // The writer's documented choices: confidence always written, "stream": null for a composite,
  // one interval per line, several beliefs as an array; the text reads back to the same file.
  const std::string text = write_intervals(f);
  EXPECT_NE(text.find("\"confidence\": 1.0"), std::string::npos) << text;
  EXPECT_NE(text.find("\"stream\": null"), std::string::npos) << text;
  std::size_t lines_with_label = 0;
  for (std::size_t p = 0; (p = text.find("{\"label\": ", p)) != std::string::npos; ++p) {
    const auto eol = text.find('\n', p);
    EXPECT_EQ(text.find("{\"label\": ", p + 1) < eol, false) << "two intervals on one line";
    ++lines_with_label;
  }
  EXPECT_EQ(lines_with_label, 5u);
  EXPECT_NE(text.find("\"beliefs\": ["), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  const auto back = parse_intervals(text);
  ASSERT_TRUE(back.value);
  EXPECT_EQ(*back.value, f);
}

}  // namespace
}  // namespace maherp::runtime
