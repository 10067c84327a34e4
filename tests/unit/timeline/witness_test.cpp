// Tests of the witness chart: lanes per slot, boxes at their samples, relation boxes, errors.
#include "maherp/timeline/witness.hpp"

#include <gtest/gtest.h>

#include "maherp/timeline/palette.hpp"
#include "png_helpers.hpp"

namespace maherp::timeline {
namespace {

using testing::decode;
using testing::pixel;
using testing::same_colour;

witness_scenario give() {
  witness_scenario w;
  w.composite = "give";
  w.dt = 0.02;
  w.slots = {{"r", "reach", 0, 41},
             {"g", "grasp", 41, 60},
             {"t", "transport", 60, 118},
             {"h", "hold", 50, 130}};
  w.relations = {"meets", "meets", "overlapped_by"};
  return w;
}

TEST(witness, one_lane_per_slot_and_a_relation_box_between_consecutive_slots) {
  auto layout = compute_witness_layout(give());
  ASSERT_TRUE(layout) << layout.error();
  ASSERT_EQ(layout->lanes.size(), 4u);
  ASSERT_EQ(layout->relations.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(layout->relations[i].y, layout->lanes[i].bottom());
    EXPECT_LE(layout->relations[i].bottom(), layout->lanes[i + 1].y);
  }
  EXPECT_LE(layout->t0, 0.0);
  EXPECT_GE(layout->t1, 130.0);
}

TEST(witness, slot_boxes_cover_their_samples) {
  const auto w = give();
  auto layout = compute_witness_layout(w);
  auto png = render_witness(w);
  ASSERT_TRUE(png) << png.error();
  testing::keep_image("witness-give.png", *png);
  cv::Mat img = decode(*png);
  ASSERT_EQ(img.cols, layout->width);
  ASSERT_EQ(img.rows, layout->height);
  // Labels are coloured in order of first appearance among the slots.
  for (std::size_t i = 0; i < w.slots.size(); ++i) {
    const rect& lane = layout->lanes[i];
    const auto& s = w.slots[i];
    const int inside = layout->column_of(s.start + 0.3 * double(s.end - s.start));
    EXPECT_TRUE(same_colour(pixel(img, inside, lane.y + 1), label_colour(i))) << s.name;
  }
  // Outside its slot, r's lane is lane background (sample 90 lies on no r endpoint guide).
  EXPECT_TRUE(
      same_colour(pixel(img, layout->column_of(90), layout->lanes[0].y + 1), lane_background));
}

TEST(witness, axis_in_seconds_or_samples) {
  auto w = give();
  auto seconds = compute_witness_layout(w);
  ASSERT_TRUE(seconds);
  ASSERT_FALSE(seconds->ticks.empty());
  // Tick values are samples; the text is their time in seconds.
  const tick& t = seconds->ticks[1];
  EXPECT_NEAR(std::stod(t.text), t.value * w.dt, 1e-9);
  w.dt = 0;
  auto samples = compute_witness_layout(w);
  for (const auto& s : samples->ticks) EXPECT_DOUBLE_EQ(std::stod(s.text), s.value);
}

TEST(witness, deterministic) {
  EXPECT_EQ(*render_witness(give()), *render_witness(give()));
}

TEST(witness, bad_scenarios_are_errors) {
  auto w = give();
  w.relations.pop_back();
  EXPECT_NE(render_witness(w).error().find("2 relations for 4 slots: expected 3"),
            std::string::npos);
  w = give();
  w.slots[1].end = w.slots[1].start;
  EXPECT_FALSE(render_witness(w));
  w = give();
  w.slots.clear();
  w.relations.clear();
  EXPECT_FALSE(render_witness(w));
  EXPECT_FALSE(render_witness(give(), {.width = 50}));
  // No relations at all is allowed (nothing to annotate).
  w = give();
  w.relations.clear();
  EXPECT_TRUE(render_witness(w));
  EXPECT_TRUE(compute_witness_layout(w)->relations.empty());
}

}  // namespace
}  // namespace maherp::timeline
