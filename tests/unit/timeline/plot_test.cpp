// Tests of the line plots and the confusion matrix: layout, pixels, scores against hand values.
#include "maherp/timeline/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "maherp/timeline/palette.hpp"
#include "png_helpers.hpp"

namespace maherp::timeline {
namespace {

using testing::decode;
using testing::near_colour;
using testing::pixel;
using testing::same_colour;

line_plot accuracy_plot() {
  line_plot p;
  p.title = "accuracy against observed samples";
  p.x_label = "observed samples";
  p.y_label = "accuracy";
  series flat{"flat", {}, {}}, rising{"rising", {}, {}};
  for (int i = 0; i <= 100; i += 5) {
    flat.x.push_back(i);
    flat.y.push_back(0.5);
    rising.x.push_back(i);
    rising.y.push_back(0.2 + 0.007 * i);
  }
  p.lines = {flat, rising};
  p.y_min = 0;
  p.y_max = 1;
  return p;
}

TEST(line_plot, layout_maps_data_to_pixels) {
  auto layout = compute_line_plot_layout(accuracy_plot());
  ASSERT_TRUE(layout) << layout.error();
  EXPECT_DOUBLE_EQ(layout->y_min, 0.0);
  EXPECT_DOUBLE_EQ(layout->y_max, 1.0);
  EXPECT_LE(layout->x_min, 0.0);
  EXPECT_GE(layout->x_max, 100.0);
  EXPECT_DOUBLE_EQ(layout->x_of(layout->x_min), layout->plot.x);
  EXPECT_DOUBLE_EQ(layout->y_of(1.0), layout->plot.y);
  EXPECT_DOUBLE_EQ(layout->y_of(0.0), layout->plot.bottom());
  // Ticks at nice values, placed where x_of / y_of say.
  ASSERT_GE(layout->y_ticks.size(), 3u);
  for (const auto& t : layout->y_ticks) {
    EXPECT_EQ(t.position, static_cast<int>(std::floor(layout->y_of(t.value))));
  }
  for (const auto& t : layout->x_ticks) {
    EXPECT_EQ(t.position, static_cast<int>(std::floor(layout->x_of(t.value))));
  }
}

TEST(line_plot, lines_are_drawn_in_series_colours) {
  const auto p = accuracy_plot();
  auto layout = compute_line_plot_layout(p);
  auto png = render_line_plot(p);
  ASSERT_TRUE(png) << png.error();
  testing::keep_image("plot-accuracy.png", *png);
  cv::Mat img = decode(*png);
  ASSERT_EQ(img.cols, 900);
  // On the flat line at x = 52.5 (between markers), the pixel is the first series' colour.
  const int x = static_cast<int>(layout->x_of(52.5));
  const int y = static_cast<int>(std::floor(layout->y_of(0.5)));
  bool found = false;
  for (int dy = -1; dy <= 1; ++dy) found |= near_colour(pixel(img, x, y + dy), label_colour(0), 10);
  EXPECT_TRUE(found);
  // The rising line at x = 52.5 has y = 0.5675.
  const int y2 = static_cast<int>(std::floor(layout->y_of(0.2 + 0.007 * 52.5)));
  found = false;
  for (int dy = -1; dy <= 1; ++dy)
    found |= near_colour(pixel(img, x, y2 + dy), label_colour(1), 10);
  EXPECT_TRUE(found);
  // Far from both lines: the plot background.
  EXPECT_TRUE(same_colour(pixel(img, x, static_cast<int>(layout->y_of(0.93))), lane_background));
  EXPECT_EQ(*png, *render_line_plot(p));
}

TEST(line_plot, stacked_panels_in_given_colours) {
  // Two panels, each a horizontal line at y = 0.5 in a colour of its own.
  const rgb red{220, 20, 20}, black{0, 0, 0};
  std::vector<line_plot> panels(2);
  for (int i = 0; i < 2; ++i) {
    panels[i].lines.push_back({"flat", {0.0, 10.0}, {0.5, 0.5}, i == 0 ? red : black});
    panels[i].lines.push_back({"ramp", {0.0, 10.0}, {0.0, 1.0}, std::nullopt});
  }
  plot_options o;
  o.width = 600;
  o.height = 250;
  auto png = render_line_plots(panels, o);
  ASSERT_TRUE(png) << png.error();
  cv::Mat img = decode(*png);
  ASSERT_EQ(img.cols, 600);
  ASSERT_EQ(img.rows, 500);
  auto layout = compute_line_plot_layout(panels[0], o);
  ASSERT_TRUE(layout) << layout.error();
  const int x = static_cast<int>(layout->x_of(2.5));
  const int y = static_cast<int>(std::floor(layout->y_of(0.5)));
  for (int i = 0; i < 2; ++i) {
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy) found |= near_colour(pixel(img, x, i * 250 + y + dy), i == 0 ? red : black, 10);
    EXPECT_TRUE(found) << "panel " << i;
  }
  // The series without a colour keeps the palette's.
  const int y2 = static_cast<int>(std::floor(layout->y_of(0.25)));
  bool found = false;
  for (int dy = -1; dy <= 1; ++dy) found |= near_colour(pixel(img, x, 250 + y2 + dy), label_colour(1), 10);
  EXPECT_TRUE(found);
  EXPECT_FALSE(render_line_plots({}, o));
  o.height = 15000;
  EXPECT_FALSE(render_line_plots(panels, o));  // 30000 px high: above the limit
}

TEST(line_plot, bad_input_is_an_error) {
  auto p = accuracy_plot();
  p.lines[0].y.pop_back();
  EXPECT_NE(render_line_plot(p).error().find("21 x values and 20 y values"), std::string::npos);
  p = accuracy_plot();
  p.y_min = 1;
  p.y_max = 1;
  EXPECT_FALSE(render_line_plot(p));
  EXPECT_FALSE(render_line_plot(accuracy_plot(), {.width = 100, .height = 100}));
  EXPECT_FALSE(render_line_plot(accuracy_plot(), {.width = 30000, .height = 500}));
  // No data and non-finite points: drawn, not crashed. An empty plot is an image of the default
  // size; a NaN point leaves the rest of its series and the other series drawn.
  auto empty = render_line_plot(line_plot{});
  ASSERT_TRUE(empty) << empty.error();
  const cv::Mat blank = decode(*empty);
  EXPECT_EQ(blank.cols, 900);
  EXPECT_GT(blank.rows, 100);
  p = accuracy_plot();
  p.lines[1].y[3] = std::nan("");
  auto with_nan = render_line_plot(p);
  ASSERT_TRUE(with_nan) << with_nan.error();
  const auto layout = compute_line_plot_layout(p);
  ASSERT_TRUE(layout) << layout.error();
  const cv::Mat img = decode(*with_nan);
  const int x = static_cast<int>(layout->x_of(52.5));
  const auto drawn_near = [&](double yv, std::size_t colour) {
    const int y = static_cast<int>(std::floor(layout->y_of(yv)));
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy)
      found |= near_colour(pixel(img, x, y + dy), label_colour(colour), 10);
    return found;
  };
  EXPECT_TRUE(drawn_near(0.5, 0));
  EXPECT_TRUE(drawn_near(0.2 + 0.007 * 52.5, 1));
}

confusion_matrix three_classes() {
  // truth rows, predicted columns.
  return {"movement classifier",
          {"reach", "grasp", "idle"},
          {8, 2, 0,  //
           1, 5, 4,  //
           0, 0, 10}};
}

TEST(confusion, scores_match_hand_computed_values) {
  auto s = score(three_classes());
  ASSERT_TRUE(s) << s.error();
  EXPECT_EQ(s->total, 30);
  EXPECT_DOUBLE_EQ(s->accuracy, 23.0 / 30.0);
  // reach: TP 8, predicted 9, support 10.
  EXPECT_DOUBLE_EQ(s->classes[0].precision, 8.0 / 9.0);
  EXPECT_DOUBLE_EQ(s->classes[0].recall, 0.8);
  EXPECT_DOUBLE_EQ(s->classes[0].f1, 2 * (8.0 / 9) * 0.8 / (8.0 / 9 + 0.8));
  // grasp: TP 5, predicted 7, support 10.
  EXPECT_DOUBLE_EQ(s->classes[1].precision, 5.0 / 7.0);
  EXPECT_DOUBLE_EQ(s->classes[1].recall, 0.5);
  // idle: TP 10, predicted 14, support 10.
  EXPECT_DOUBLE_EQ(s->classes[2].precision, 10.0 / 14.0);
  EXPECT_DOUBLE_EQ(s->classes[2].recall, 1.0);
  const double f1_sum = s->classes[0].f1 + s->classes[1].f1 + s->classes[2].f1;
  EXPECT_DOUBLE_EQ(s->macro_f1, f1_sum / 3);
}

TEST(confusion, undefined_scores_are_zero) {
  auto s = score({"", {"a", "b"}, {0, 0, 0, 3}});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->classes[0].precision, 0.0);
  EXPECT_EQ(s->classes[0].recall, 0.0);
  EXPECT_EQ(s->classes[0].f1, 0.0);
  EXPECT_DOUBLE_EQ(s->macro_f1, 1.0);  // "a" never occurs nor is predicted: left out
}

TEST(confusion, cells_are_coloured_by_row_share) {
  const auto m = three_classes();
  auto layout = compute_confusion_layout(m);
  auto png = render_confusion_matrix(m);
  ASSERT_TRUE(png) << png.error();
  testing::keep_image("confusion.png", *png);
  cv::Mat img = decode(*png);
  ASSERT_EQ(img.cols, layout->width);
  ASSERT_EQ(img.rows, layout->height);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      const rect c = layout->cell_rect(i, j);
      const double share = double(m.counts[i * 3 + j]) / 10.0;
      EXPECT_TRUE(same_colour(pixel(img, c.x + 2, c.y + 2), heat_colour(share))) << i << "," << j;
    }
  }
  EXPECT_EQ(heat_colour(0), (rgb{247, 251, 255}));
  EXPECT_EQ(heat_colour(1), (rgb{8, 48, 107}));
  EXPECT_GT(layout->scores.x, layout->matrix.right());
}

TEST(confusion, bad_matrices_are_errors) {
  EXPECT_FALSE(render_confusion_matrix({"", {"a", "b"}, {1, 2, 3}}));
  EXPECT_NE(render_confusion_matrix({"", {"a", "b"}, {1, -2, 3, 4}}).error().find("negative"),
            std::string::npos);
  EXPECT_FALSE(render_confusion_matrix({"", {}, {}}));
  confusion_matrix many{"", {}, {}};
  for (int i = 0; i < 300; ++i) many.labels.push_back("l" + std::to_string(i));
  many.counts.assign(300 * 300, 1);
  EXPECT_NE(render_confusion_matrix(many).error().find("do not fit"), std::string::npos);
}

}  // namespace
}  // namespace maherp::timeline
