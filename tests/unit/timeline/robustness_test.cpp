// Randomised inputs for the renderer: every valid file and option set either draws a PNG of the
// size the layout promised, with every rectangle inside it, or fails with a message.
#include <gtest/gtest.h>

#include <random>

#include "maherp/timeline/timeline.hpp"
#include "png_helpers.hpp"

namespace maherp::timeline {
namespace {

runtime::intervals_file random_file(std::mt19937& rng) {
  std::uniform_int_distribution<int> small(0, 3), len(1, 400), label(0, 12);
  std::uniform_real_distribution<double> unit(0, 1);
  runtime::intervals_file f;
  f.task = "random";
  f.dt = std::pow(10.0, -3.0 + 1.5 * unit(rng));
  const int tracks = small(rng);
  for (int t = 0; t < tracks; ++t) {
    runtime::track tr{"track" + std::to_string(t), {}};
    const int n = std::uniform_int_distribution<int>(0, 60)(rng);
    for (int i = 0; i < n; ++i) {
      const int level = small(rng) % 3;
      std::optional<std::string> stream;
      if (small(rng) > 0) stream = "s" + std::to_string(small(rng) % 2);
      const std::int64_t start = std::uniform_int_distribution<std::int64_t>(0, 3000)(rng);
      tr.intervals.push_back(
          {"l" + std::to_string(label(rng)), level, stream, start, start + len(rng), unit(rng)});
    }
    f.tracks.push_back(std::move(tr));
  }
  if (tracks > 0 && small(rng) > 1) {
    runtime::beliefs b{"track0", std::nullopt, {}, 0, {}};
    for (const auto& iv : f.tracks[0].intervals) {
      if (iv.level == 0 &&
          std::find(b.labels.begin(), b.labels.end(), iv.label) == b.labels.end()) {
        b.labels.push_back(iv.label);
      }
    }
    if (b.labels.empty()) b.labels = {"l0"};
    b.start = std::uniform_int_distribution<std::int64_t>(0, 500)(rng);
    const int rows = std::uniform_int_distribution<int>(1, 2000)(rng);
    for (int r = 0; r < rows; ++r) {
      double total = 0;
      std::vector<double> row;
      for (std::size_t c = 0; c < b.labels.size(); ++c)
        row.push_back(unit(rng) + 1e-3), total += row.back();
      for (double v : row) b.values.push_back(v / total);
    }
    f.belief_sets.push_back(std::move(b));
  }
  return f;
}

bool inside(const rect& r, int w, int h) {
  return r.x >= 0 && r.y >= 0 && r.right() <= w && r.bottom() <= h && r.width >= 0 && r.height >= 0;
}

TEST(timeline_robustness, random_files_and_options_render_or_fail_cleanly) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(0, 1);
  int drawn = 0;
  for (int i = 0; i < 40; ++i) {
    const auto f = random_file(rng);
    ASSERT_TRUE(runtime::validate_intervals(f).empty());
    render_options o;
    o.width = std::uniform_int_distribution<int>(300, 1400)(rng);
    if (unit(rng) < 0.4) o.from = unit(rng) * 3;
    if (unit(rng) < 0.4) o.to = unit(rng) * 6;
    if (unit(rng) < 0.3) o.row_seconds = 0.05 + unit(rng) * 2;
    if (unit(rng) < 0.2) o.wrap = false;
    auto layout = compute_layout(f, o);
    auto png = render_timeline(f, o);
    ASSERT_EQ(layout.value.has_value(), png.value.has_value()) << layout.error() << png.error();
    if (!png) {
      EXPECT_FALSE(png.error().empty());
      continue;
    }
    ++drawn;
    cv::Mat img = testing::decode(*png);
    ASSERT_EQ(img.cols, layout->width);
    ASSERT_EQ(img.rows, layout->height);
    for (const auto& row : layout->rows) {
      EXPECT_TRUE(inside(row.plot, img.cols, img.rows));
      EXPECT_LT(row.axis_y, img.rows);
      for (const auto& lane : row.lanes) {
        for (const auto& sub : lane.tracks) EXPECT_TRUE(inside(sub, img.cols, img.rows));
      }
      for (const auto& strip : row.beliefs) EXPECT_TRUE(inside(strip.box, img.cols, img.rows));
      for (const auto& t : row.ticks) {
        EXPECT_GE(t.position, row.plot.x);
        EXPECT_LE(t.position, row.plot.right());
      }
    }
  }
  EXPECT_GT(drawn, 20);
}

}  // namespace
}  // namespace maherp::timeline
