// Tests of the timeline renderer: pixels at the places the layout says, ticks, wrapping, cropping.
#include "maherp/timeline/timeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "maherp/timeline/palette.hpp"
#include "png_helpers.hpp"

namespace maherp::timeline {
namespace {

using runtime::interval;
using runtime::intervals_file;
using testing::decode;
using testing::pixel;
using testing::same_colour;

// dt 0.1 s; one track: a [0, 1) s, b [1, 3) s, gap, c [4, 5) s, all on stream "s" at level 0.
intervals_file simple_file() {
  intervals_file f;
  f.task = "simple";
  f.dt = 0.1;
  f.tracks = {
      {"truth",
       {{"a", 0, "s", 0, 10, 1.0}, {"b", 0, "s", 10, 30, 1.0}, {"c", 0, "s", 40, 50, 1.0}}}};
  return f;
}

bool is_tick_column(const row_layout& row, int column) {
  return std::any_of(row.ticks.begin(), row.ticks.end(),
                     [&](const tick& t) { return t.position == column; });
}

// The pixel of `sub` at time t, one row below the lane's top edge (clear of any label text).
rgb lane_pixel(const cv::Mat& img, const row_layout& row, const rect& sub, double t) {
  return pixel(img, row.column_of(t), sub.y + 1);
}

TEST(timeline_layout, maps_time_to_columns_linearly) {
  auto layout = compute_layout(simple_file(), {.width = 1000});
  ASSERT_TRUE(layout) << layout.error();
  ASSERT_EQ(layout->rows.size(), 1u);
  const row_layout& row = layout->rows[0];
  EXPECT_DOUBLE_EQ(layout->from, 0.0);
  EXPECT_DOUBLE_EQ(layout->to, 5.0);  // the end of the last interval
  EXPECT_DOUBLE_EQ(row.x_of(0.0), row.plot.x);
  EXPECT_DOUBLE_EQ(row.x_of(5.0), row.plot.right());
  EXPECT_DOUBLE_EQ(row.x_of(2.5), row.plot.x + row.plot.width / 2.0);
  EXPECT_EQ(layout->width, 1000);
  ASSERT_EQ(row.lanes.size(), 1u);
  ASSERT_EQ(row.lanes[0].tracks.size(), 1u);
  EXPECT_FALSE(row.lanes[0].mismatch.has_value());
}

TEST(timeline_render, interval_columns_have_the_label_colour_and_gaps_the_background) {
  const auto file = simple_file();
  auto layout = compute_layout(file, {.width = 1000});
  auto png = render_timeline(file, {.width = 1000});
  ASSERT_TRUE(png) << png.error();
  cv::Mat img = decode(*png);
  ASSERT_EQ(img.cols, layout->width);
  ASSERT_EQ(img.rows, layout->height);
  const row_layout& row = layout->rows[0];
  const rect& sub = row.lanes[0].tracks[0];
  // Colour indices by first appearance: a 0, b 1, c 2.
  EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, 0.55), label_colour(0)));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, 2.05), label_colour(1)));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, 4.55), label_colour(2)));
  // Also the lowest row of the box.
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(2.05), sub.bottom() - 1), label_colour(1)));
  // The gap [3, 4) s shows the lane background (away from grid lines).
  for (double t : {3.13, 3.37, 3.61, 3.87}) {
    if (is_tick_column(row, row.column_of(t))) continue;
    EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, t), lane_background)) << t;
  }
  // Above and below the lane: image background.
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(2.05), sub.y - 1), background));
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(2.05), sub.bottom()), background));
}

TEST(timeline_render, boxes_end_at_their_boundaries) {
  const auto file = simple_file();
  auto layout = compute_layout(file, {.width = 1000});
  cv::Mat img = decode(*render_timeline(file, {.width = 1000}));
  const row_layout& row = layout->rows[0];
  const rect& sub = row.lanes[0].tracks[0];
  // b ends at 3 s: the column whose centre is just before 3 s is b, the one just after is not.
  const int last_b = static_cast<int>(std::ceil(row.x_of(3.0) - 0.5)) - 1;
  EXPECT_TRUE(same_colour(pixel(img, last_b, sub.y + 1), label_colour(1)));
  EXPECT_FALSE(same_colour(pixel(img, last_b + 1, sub.y + 1), label_colour(1)));
}

TEST(timeline_render, ticks_are_at_nice_steps_and_expected_columns) {
  const auto file = simple_file();
  auto layout = compute_layout(file, {.width = 1000});
  cv::Mat img = decode(*render_timeline(file, {.width = 1000}));
  const row_layout& row = layout->rows[0];
  const double step = layout->tick_step;
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
              std::abs(mantissa - 5) < 1e-9)
      << step;
  ASSERT_GE(row.ticks.size(), 3u);
  EXPECT_DOUBLE_EQ(row.ticks.front().value, 0.0);
  const double px_per_s = row.plot.width / 5.0;
  for (std::size_t i = 0; i < row.ticks.size(); ++i) {
    const tick& t = row.ticks[i];
    EXPECT_NEAR(t.value, i * step, 1e-9);
    const int expected = row.plot.x + static_cast<int>(std::floor(t.value * px_per_s + 1e-9));
    EXPECT_EQ(t.position, expected) << t.value;
    // The tick mark is drawn under the axis line, and nothing halfway to the next one.
    EXPECT_TRUE(same_colour(pixel(img, t.position, row.axis_y + 2), axis_colour)) << t.value;
    if (i + 1 < row.ticks.size()) {
      const int mid = (t.position + row.ticks[i + 1].position) / 2;
      EXPECT_TRUE(same_colour(pixel(img, mid, row.axis_y + 2), background));
    }
  }
  // The axis line spans the plot.
  EXPECT_TRUE(same_colour(pixel(img, row.plot.x + 3, row.axis_y), axis_colour));
  EXPECT_TRUE(same_colour(pixel(img, row.plot.right() - 3, row.axis_y), axis_colour));
  // Texts carry as many decimals as the step needs.
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char want[32];
  std::snprintf(want, sizeof want, "%.*f", decimals, row.ticks[1].value);
  EXPECT_EQ(row.ticks[1].text, want);
}

TEST(timeline_render, same_input_gives_identical_bytes) {
  intervals_file f = simple_file();
  f.tracks.push_back({"inferred", {{"a", 0, "s", 0, 12, 0.6}, {"c", 0, "s", 12, 50, 0.9}}});
  f.belief_sets = {{"inferred", "s", {"a", "b", "c"}, 0, std::vector<double>(150, 1.0 / 3)}};
  auto one = render_timeline(f, {});
  auto two = render_timeline(f, {});
  ASSERT_TRUE(one) << one.error();
  ASSERT_TRUE(two);
  EXPECT_EQ(*one, *two);
  testing::keep_image("timeline-deterministic.png", *one);
}

TEST(timeline_render, confidence_sets_the_opacity) {
  intervals_file f = simple_file();
  f.tracks[0].intervals[1].confidence = 0.5;
  auto layout = compute_layout(f, {.width = 1000});
  cv::Mat img = decode(*render_timeline(f, {.width = 1000}));
  const row_layout& row = layout->rows[0];
  const rect& sub = row.lanes[0].tracks[0];
  EXPECT_TRUE(
      same_colour(lane_pixel(img, row, sub, 2.05), blend(label_colour(1), lane_background, 0.6)));
}

TEST(timeline_render, lanes_group_by_level_with_level_zero_at_the_bottom) {
  intervals_file f;
  f.task = "lanes";
  f.dt = 0.1;
  f.tracks = {{"truth",
               {{"x", 0, "right", 0, 10, 1.0},
                {"y", 0, "left", 0, 10, 1.0},
                {"g", 1, std::nullopt, 0, 10, 1.0},
                {"h", 1, "left", 0, 10, 1.0},
                {"t", 2, std::nullopt, 0, 10, 1.0}}}};
  auto layout = compute_layout(f, {.width = 1000});
  ASSERT_TRUE(layout) << layout.error();
  const auto& lanes = layout->rows[0].lanes;
  ASSERT_EQ(lanes.size(), 5u);
  const std::vector<std::pair<int, std::optional<std::string>>> expected = {
      {2, std::nullopt}, {1, std::nullopt}, {1, "left"}, {0, "left"}, {0, "right"}};
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    EXPECT_EQ(lanes[i].level, expected[i].first) << i;
    EXPECT_EQ(lanes[i].stream, expected[i].second) << i;
    if (i > 0) EXPECT_GT(lanes[i].tracks[0].y, lanes[i - 1].tracks[0].bottom());
  }
  // Each interval lands in its own lane.
  cv::Mat img = decode(*render_timeline(f, {.width = 1000}));
  const row_layout& row = layout->rows[0];
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lanes[4].tracks[0], 0.5), layout->colour_of("x")));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lanes[3].tracks[0], 0.5), layout->colour_of("y")));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lanes[1].tracks[0], 0.5), layout->colour_of("g")));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lanes[0].tracks[0], 0.5), layout->colour_of("t")));
}

TEST(timeline_render, paired_tracks_and_mismatch_marker) {
  intervals_file f;
  f.task = "pair";
  f.dt = 0.1;
  f.tracks = {{"truth", {{"a", 0, "s", 0, 20, 1.0}}},
              {"inferred", {{"a", 0, "s", 0, 15, 1.0}, {"b", 0, "s", 15, 20, 1.0}}}};
  auto layout = compute_layout(f, {.width = 1000});
  ASSERT_TRUE(layout) << layout.error();
  const row_layout& row = layout->rows[0];
  const lane_layout& lane = row.lanes[0];
  ASSERT_EQ(lane.tracks.size(), 2u);
  ASSERT_TRUE(lane.mismatch.has_value());
  EXPECT_LT(lane.tracks[0].bottom(), lane.tracks[1].y + 1);
  EXPECT_LE(lane.tracks[1].bottom(), lane.mismatch->y);
  cv::Mat img = decode(*render_timeline(f, {.width = 1000}));
  const int my = lane.mismatch->centre_y();
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(1.75), my), mismatch_colour));
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(0.75), my), background));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lane.tracks[0], 1.75), label_colour(0)));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, lane.tracks[1], 1.75), label_colour(1)));
}

TEST(timeline_render, belief_strip_stacks_label_colours) {
  intervals_file f;
  f.task = "beliefs";
  f.dt = 0.1;
  f.tracks = {{"inferred", {{"a", 0, "s", 0, 10, 1.0}, {"b", 0, "s", 10, 30, 1.0}}}};
  runtime::beliefs b{"inferred", std::nullopt, {"a", "b"}, 0, {}};
  for (int r = 0; r < 30; ++r) {
    const double pa = r < 10 ? 1.0 : (r < 20 ? 0.0 : 0.5);
    b.values.push_back(pa);
    b.values.push_back(1.0 - pa);
  }
  f.belief_sets = {b};
  auto layout = compute_layout(f, {.width = 1000});
  ASSERT_TRUE(layout) << layout.error();
  const row_layout& row = layout->rows[0];
  ASSERT_EQ(row.beliefs.size(), 1u);
  const rect box = row.beliefs[0].box;
  EXPECT_GT(box.y, row.lanes.back().tracks.back().bottom());  // under level 0
  cv::Mat img = decode(*render_timeline(f, {.width = 1000}));
  for (int y = box.y; y < box.bottom(); y += 3) {
    EXPECT_TRUE(same_colour(pixel(img, row.column_of(0.55), y), label_colour(0))) << y;
    EXPECT_TRUE(same_colour(pixel(img, row.column_of(1.55), y), label_colour(1))) << y;
  }
  // 50/50: "a" (first column) fills the lower half, "b" the upper half.
  const int c = row.column_of(2.55);
  EXPECT_TRUE(same_colour(pixel(img, c, box.bottom() - 2), label_colour(0)));
  EXPECT_TRUE(same_colour(pixel(img, c, box.y + 1), label_colour(1)));
  EXPECT_TRUE(same_colour(pixel(img, c, box.y + box.height / 2 + 2), label_colour(0)));
  EXPECT_TRUE(same_colour(pixel(img, c, box.y + box.height / 2 - 2), label_colour(1)));
  // Without beliefs there is no strip.
  render_options no_beliefs;
  no_beliefs.beliefs = false;
  EXPECT_TRUE(compute_layout(f, no_beliefs)->rows[0].beliefs.empty());
}

TEST(timeline_render, long_labels_never_overflow_their_box) {
  intervals_file f;
  f.task = "narrow";
  f.dt = 0.1;
  f.tracks = {
      {"truth",
       {{"an_extremely_long_label_name", 0, "s", 40, 42, 1.0}, {"fits", 0, "s", 0, 20, 1.0}}}};
  render_options o;
  o.width = 1000;
  o.to = 10.0;
  auto layout = compute_layout(f, o);
  cv::Mat img = decode(*render_timeline(f, o));
  const row_layout& row = layout->rows[0];
  const rect& sub = row.lanes[0].tracks[0];
  // Every pixel of the lane between 2.2 s and 3.9 s and between 4.3 s and 10 s is lane
  // background or a grid line: no text spilled out of the narrow box.
  for (auto [a, b] : {std::pair{2.2, 3.9}, std::pair{4.3, 9.9}}) {
    for (int x = row.column_of(a); x <= row.column_of(b); ++x) {
      for (int y = sub.y; y < sub.bottom(); ++y) {
        rgb p = pixel(img, x, y);
        ASSERT_TRUE(p == lane_background || p == grid_colour) << "x " << x << " y " << y;
      }
    }
  }
  // The label that fits is written: some pixel inside its box differs from its fill.
  bool text = false;
  for (int x = row.column_of(0.1); x < row.column_of(1.9) && !text; ++x) {
    for (int y = sub.y; y < sub.bottom(); ++y) text |= !(pixel(img, x, y) == label_colour(1));
  }
  EXPECT_TRUE(text);
}

TEST(timeline_render, wrapping_puts_intervals_in_their_rows) {
  intervals_file f;
  f.task = "wrap";
  f.dt = 0.01;
  f.tracks = {{"truth",
               {{"a", 0, "s", 2500, 2700, 1.0},      // 25-27 s: row 2
                {"b", 0, "s", 3800, 4200, 1.0},      // 38-42 s: rows 3 and 4
                {"c", 0, "s", 9900, 10000, 1.0}}}};  // 99-100 s: row 9
  render_options o;
  o.width = 1000;
  o.row_seconds = 10.0;
  auto layout = compute_layout(f, o);
  ASSERT_TRUE(layout) << layout.error();
  ASSERT_EQ(layout->rows.size(), 10u);
  cv::Mat img = decode(*render_timeline(f, o));
  auto at = [&](std::size_t r, double t) {
    const row_layout& row = layout->rows[r];
    return lane_pixel(img, row, row.lanes[0].tracks[0], t);
  };
  EXPECT_EQ(layout->row_of(26.0), std::optional<std::size_t>(2));
  EXPECT_TRUE(same_colour(at(2, 26.3), label_colour(0)));
  // The same column in the rows above and below is empty.
  EXPECT_TRUE(same_colour(at(1, 16.3), lane_background));
  EXPECT_TRUE(same_colour(at(3, 36.3), lane_background));
  // b spans the boundary at 40 s.
  EXPECT_TRUE(same_colour(at(3, 39.5), label_colour(1)));
  EXPECT_TRUE(same_colour(at(4, 40.5), label_colour(1)));
  EXPECT_TRUE(same_colour(at(4, 42.7), lane_background));
  EXPECT_TRUE(same_colour(at(9, 99.5), label_colour(2)));
  // Rows share one scale and sit one under the other.
  for (std::size_t r = 1; r < layout->rows.size(); ++r) {
    EXPECT_EQ(layout->rows[r].plot.x, layout->rows[0].plot.x);
    EXPECT_EQ(layout->rows[r].plot.width, layout->rows[0].plot.width);
    EXPECT_GT(layout->rows[r].plot.y, layout->rows[r - 1].axis_y);
    EXPECT_DOUBLE_EQ(layout->rows[r].t0, 10.0 * static_cast<double>(r));
  }
}

TEST(timeline_render, automatic_wrapping_keeps_long_recordings_legible) {
  intervals_file f;
  f.task = "long";
  f.dt = 0.01;
  f.tracks = {{"truth", {{"a", 0, "s", 0, 60000, 1.0}}}};  // 10 minutes
  auto layout = compute_layout(f, {});
  ASSERT_TRUE(layout) << layout.error();
  EXPECT_GT(layout->rows.size(), 1u);
  const double px_per_s = layout->rows[0].plot.width / layout->row_seconds;
  EXPECT_GE(px_per_s, auto_wrap_min_pixels_per_second);
  EXPECT_DOUBLE_EQ(std::fmod(600.0, layout->row_seconds), 0.0);  // a round duration
  // A short recording stays in one row.
  f.tracks[0].intervals[0].end = 500;
  EXPECT_EQ(compute_layout(f, {})->rows.size(), 1u);
}

TEST(timeline_render, cropping_shows_only_the_range) {
  intervals_file f;
  f.task = "crop";
  f.dt = 0.01;
  f.tracks = {{"truth", {{"a", 0, "s", 500, 700, 1.0}, {"b", 0, "s", 2500, 2700, 1.0}}}};
  render_options o;
  o.width = 1000;
  o.from = 20.0;
  o.to = 30.0;
  auto layout = compute_layout(f, o);
  ASSERT_TRUE(layout) << layout.error();
  ASSERT_EQ(layout->rows.size(), 1u);
  const row_layout& row = layout->rows[0];
  EXPECT_DOUBLE_EQ(row.t0, 20.0);
  EXPECT_DOUBLE_EQ(row.x_of(25.0), row.plot.x + row.plot.width / 2.0);
  cv::Mat img = decode(*render_timeline(f, o));
  const rect& sub = row.lanes[0].tracks[0];
  EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, 26.0), label_colour(1)));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, sub, 22.3), lane_background));
  // "a" (5-7 s) is outside: no pixel of its colour anywhere in the lane.
  for (int x = row.plot.x; x < row.plot.right(); ++x) {
    ASSERT_FALSE(pixel(img, x, sub.y + 1) == label_colour(0)) << x;
  }
  // An interval cut by the crop starts at the plot edge.
  o.from = 26.0;
  auto cut = compute_layout(f, o);
  cv::Mat img2 = decode(*render_timeline(f, o));
  EXPECT_TRUE(
      same_colour(pixel(img2, cut->rows[0].plot.x + 1, cut->rows[0].lanes[0].tracks[0].y + 1),
                  label_colour(1)));
}

TEST(timeline_render, labels_list_fixes_colours) {
  intervals_file f = simple_file();
  f.labels = std::vector<std::string>{"z", "c", "b", "a"};
  auto layout = compute_layout(f, {.width = 1000});
  cv::Mat img = decode(*render_timeline(f, {.width = 1000}));
  const row_layout& row = layout->rows[0];
  EXPECT_TRUE(same_colour(lane_pixel(img, row, row.lanes[0].tracks[0], 0.55), label_colour(3)));
  EXPECT_TRUE(same_colour(lane_pixel(img, row, row.lanes[0].tracks[0], 4.55), label_colour(1)));
}

TEST(timeline_render, track_selection_and_order) {
  intervals_file f = simple_file();
  f.tracks.push_back({"inferred", {{"c", 0, "s", 0, 50, 1.0}}});
  render_options o;
  o.tracks = {"inferred", "truth"};
  auto layout = compute_layout(f, o);
  ASSERT_TRUE(layout) << layout.error();
  EXPECT_EQ(layout->tracks, (std::vector<std::size_t>{1, 0}));
  o.tracks = {"inferred"};
  EXPECT_EQ(compute_layout(f, o)->rows[0].lanes[0].tracks.size(), 1u);
  o.tracks = {"nope"};
  EXPECT_NE(compute_layout(f, o).error().find("no track named 'nope'"), std::string::npos);
}

TEST(timeline_render, bad_requests_are_errors) {
  const auto f = simple_file();
  EXPECT_FALSE(render_timeline(f, {.width = 100}));
  EXPECT_FALSE(render_timeline(f, {.width = 30000}));
  render_options o;
  o.from = 3.0;
  o.to = 2.0;
  EXPECT_FALSE(render_timeline(f, o));
  o = {};
  o.row_seconds = 0.001;  // 5000 rows
  auto tall = render_timeline(f, o);
  ASSERT_FALSE(tall);
  EXPECT_NE(tall.error().find("above the limit of 20000"), std::string::npos) << tall.error();
  o = {};
  o.row_seconds = -1;
  EXPECT_FALSE(render_timeline(f, o));
  o = {};
  o.to = std::nan("");
  EXPECT_FALSE(render_timeline(f, o));
  intervals_file bad = f;
  bad.dt = 0;
  EXPECT_FALSE(render_timeline(bad, {}));
  // Too many lanes for the height limit.
  intervals_file many = f;
  for (int i = 0; i < 2000; ++i) {
    many.tracks[0].intervals.push_back({"a", 0, "stream" + std::to_string(i), 0, 10, 1.0});
  }
  auto lanes = render_timeline(many, {});
  ASSERT_FALSE(lanes);
  EXPECT_NE(lanes.error().find("above the limit"), std::string::npos) << lanes.error();
}

TEST(timeline_render, huge_spans_fail_cleanly_or_fit_in_one_row) {
  intervals_file f;
  f.task = "huge";
  f.dt = 0.01;
  f.tracks = {
      {"truth", {{"a", 0, "s", 0, 5, 1.0}, {"b", 0, "s", 5, runtime::intervals_max_sample, 0.5}}}};
  auto wrapped = render_timeline(f, {});
  EXPECT_FALSE(wrapped);
  EXPECT_NE(wrapped.error().find("crop"), std::string::npos);
  render_options one_row;
  one_row.wrap = false;
  auto png = render_timeline(f, one_row);
  ASSERT_TRUE(png) << png.error();
  const cv::Mat img = decode(*png);
  ASSERT_FALSE(img.empty());
  // One row over the whole span: b (label colour 1 at confidence 0.5: opacity 0.6) fills the plot
  // beyond its first few columns (a quarter of the way, away from its name in the middle); the
  // image has the layout's size.
  const auto layout = compute_layout(f, one_row);
  ASSERT_TRUE(layout) << layout.error();
  EXPECT_EQ(img.cols, layout->width);
  EXPECT_EQ(img.rows, layout->height);
  ASSERT_EQ(layout->rows.size(), 1u);
  const row_layout& row = layout->rows[0];
  const rect& lane = row.lanes[0].tracks[0];
  const double quarter = runtime::intervals_max_sample * f.dt / 4;
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(quarter), lane.y + lane.height / 2),
                          blend(label_colour(1), lane_background, 0.6)));
}

TEST(timeline_render, empty_file_draws_an_empty_chart) {
  intervals_file f;
  f.task = "empty";
  f.dt = 0.1;
  auto png = render_timeline(f, {});
  ASSERT_TRUE(png) << png.error();
  const cv::Mat img = decode(*png);
  ASSERT_FALSE(img.empty());
  // The chart has its axis: the line and tick 0 in the axis colour where the layout puts them.
  const auto layout = compute_layout(f, {});
  ASSERT_TRUE(layout) << layout.error();
  EXPECT_EQ(img.cols, 1600);
  ASSERT_FALSE(layout->rows.empty());
  const row_layout& row = layout->rows[0];
  EXPECT_TRUE(same_colour(pixel(img, row.plot.x + 3, row.axis_y), axis_colour));
  ASSERT_FALSE(row.ticks.empty());
  EXPECT_EQ(row.ticks[0].position, row.plot.x);
  EXPECT_TRUE(same_colour(pixel(img, row.plot.x, row.axis_y + 2), axis_colour));
  f.tracks = {{"truth", {}}};
  auto again = render_timeline(f, {});
  ASSERT_TRUE(again) << again.error();
  EXPECT_EQ(decode(*again).cols, 1600);
}

}  // namespace
}  // namespace maherp::timeline

namespace maherp::timeline {
namespace {

TEST(timeline_render, overlapping_intervals_of_one_lane_share_it_in_sub_rows) {
  // Two composite instances (no stream) that overlap in [1, 2) s, and a third after both.
  intervals_file f;
  f.task = "overlap";
  f.dt = 0.1;
  f.tracks = {{"truth",
               {{"p", 1, std::nullopt, 0, 20, 1.0}, {"q", 1, std::nullopt, 10, 30, 1.0},
                {"r", 1, std::nullopt, 35, 50, 1.0}}}};
  auto layout = compute_layout(f, {.width = 1000});
  ASSERT_TRUE(layout) << layout.error();
  auto png = render_timeline(f, {.width = 1000});
  ASSERT_TRUE(png) << png.error();
  cv::Mat img = decode(*png);
  const row_layout& row = layout->rows[0];
  ASSERT_EQ(row.lanes.size(), 1u);
  const rect& sub = row.lanes[0].tracks[0];
  const int upper = sub.y + 1, lower = sub.bottom() - 2;
  // Where both hold, p is in the upper half and q in the lower half: neither hides the other.
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(1.55), upper), label_colour(0)));
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(1.55), lower), label_colour(1)));
  // Before q starts, the lower half is the lane's background; after p ends, q keeps its sub-row.
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(0.55), lower), lane_background));
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(2.55), lower), label_colour(1)));
  // r overlaps nothing it shares a sub-row with: first fit puts it in the upper sub-row.
  EXPECT_TRUE(same_colour(pixel(img, row.column_of(4.25), upper), label_colour(2)));
}

}  // namespace
}  // namespace maherp::timeline
