// Tests of `maherp render` run as a user would: exit codes, messages, atomic output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "maherp/runtime/intervals.hpp"
#include "maherp/timeline/palette.hpp"
#include "maherp/timeline/timeline.hpp"
#include "png_helpers.hpp"

namespace maherp::timeline {
namespace {

namespace fs = std::filesystem;

struct run_result {
  int status = -1;
  std::string err;
};

#ifdef MAHERP_EXE
run_result run_render(const std::string& args) {
  // One file per test process: ctest runs the cases of this fixture side by side.
  const fs::path err_file =
      fs::temp_directory_path() / ("maherp_render_test." + std::to_string(::getpid()) + ".err");
  const std::string cmd = std::string("'") + MAHERP_EXE + "' render " + args + " 2>'" +
                          err_file.string() + "' >/dev/null";
  const int raw = std::system(cmd.c_str());
  run_result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}
#endif

class render_cli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef MAHERP_EXE
    GTEST_SKIP() << "the maherp executable is not part of this build";
#else
    dir_ = fs::temp_directory_path() / ("maherp_render_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
#endif
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const {
    return (dir_ / name).string();
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  fs::path dir_;
};

const std::string example = std::string(MAHERP_SOURCE_DIR) + "/examples/intervals/handover.json";

#ifdef MAHERP_EXE
TEST_F(render_cli, writes_the_same_bytes_as_the_library) {
  auto r = run_render("'" + example + "' -o '" + path("out.png") + "' --width 1200");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(path("out.png"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto file = runtime::read_intervals_file(example);
  ASSERT_TRUE(file.value);
  auto png = render_timeline(*file.value, {.width = 1200});
  ASSERT_TRUE(png);
  EXPECT_EQ(bytes, *png);
  // No temporary file is left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1);
}

TEST_F(render_cli, bad_intervals_exit_1_with_locations_and_leave_no_file) {
  write("bad.json",
        R"({"format": "maherp.intervals", "version": 1, "task": "t", "dt": 0.1, "tracks": [
             {"name": "a", "intervals": [{"label": "x", "level": 0, "start": 5, "end": 3}]}]})");
  auto r = run_render("'" + path("bad.json") + "' -o '" + path("out.png") + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("bad.json: at /tracks/0/intervals/0/end: end (3) must be greater"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(path("out.png")));
}

TEST_F(render_cli, a_chart_too_tall_exits_1) {
  auto r = run_render("'" + example + "' -o '" + path("out.png") + "' --row-seconds 0.001");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("above the limit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.png")));
}

TEST_F(render_cli, usage_and_io_errors_exit_2) {
  EXPECT_EQ(run_render("'" + path("missing.json") + "' -o '" + path("out.png") + "'").status, 2);
  EXPECT_EQ(run_render("'" + example + "' -o '" + path("out.png") + "' --bogus").status, 2);
  EXPECT_EQ(run_render("'" + example + "'").status, 2);  // no -o
  EXPECT_EQ(run_render("'" + example + "' -o '" + path("o.png") + "' --width 12").status, 2);
  EXPECT_EQ(run_render("'" + example + "' -o '" + path("o.png") + "' --from 3 --to 1").status, 2);
  EXPECT_EQ(run_render("'" + example + "' -o '" + path("o.png") + "' --from abc").status, 2);
  EXPECT_EQ(run_render("'" + example + "' -o '" + path("no/such/dir/o.png") + "'").status, 2);
  EXPECT_EQ(run_render("--help").status, 0);
}

TEST_F(render_cli, time_units_are_read) {
  auto a = run_render("'" + example + "' -o '" + path("a.png") + "' --from 500ms --to 0.05min");
  auto b = run_render("'" + example + "' -o '" + path("b.png") + "' --from 0.5 --to 3s");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  std::ifstream fa(path("a.png"), std::ios::binary), fb(path("b.png"), std::ios::binary);
  std::string sa((std::istreambuf_iterator<char>(fa)), {}),
      sb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_EQ(sa, sb);
}

// --from/--to move the time axis: in the crop [0.5 s, 2.5 s] the ticks of 1 s and 2 s lie a
// quarter and three quarters across the plot, columns computed here from the plot rectangle
// alone; without the crop the 2 s tick is elsewhere.
TEST_F(render_cli, from_and_to_set_the_time_axis) {
  auto r = run_render("'" + example + "' -o '" + path("crop.png") + "' --width 1200 --from 0.5 --to 2.5");
  ASSERT_EQ(r.status, 0) << r.err;
  auto full = run_render("'" + example + "' -o '" + path("full.png") + "' --width 1200");
  ASSERT_EQ(full.status, 0) << full.err;
  const auto read = [&](const char* name) {
    std::ifstream in(path(name), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const cv::Mat crop = testing::decode(read("crop.png")), whole = testing::decode(read("full.png"));
  ASSERT_FALSE(crop.empty());
  ASSERT_FALSE(whole.empty());

  auto file = runtime::read_intervals_file(example);
  ASSERT_TRUE(file.value);
  // Only the geometry is taken from the layout: the plot rectangle and the axis row.
  const auto layout = compute_layout(*file.value, {.width = 1200, .from = 0.5, .to = 2.5});
  ASSERT_TRUE(layout);
  ASSERT_EQ(layout->rows.size(), 1u);
  const row_layout& row = layout->rows[0];
  const auto column = [&](double t) {
    return row.plot.x + static_cast<int>(std::floor((t - 0.5) * row.plot.width / 2.0 + 1e-9));
  };
  const int y = row.axis_y + 2;  // inside the tick marks, below the axis line
  EXPECT_TRUE(testing::same_colour(testing::pixel(crop, column(1.0), y), axis_colour));
  EXPECT_TRUE(testing::same_colour(testing::pixel(crop, column(2.0), y), axis_colour));
  // halfway between ticks (the step divides 1 s, at most 0.5 s here) there is no tick
  EXPECT_TRUE(testing::same_colour(testing::pixel(crop, column(2.0) + 3, y), background));

  const auto whole_layout = compute_layout(*file.value, {.width = 1200});
  ASSERT_TRUE(whole_layout);
  const row_layout& first = whole_layout->rows[0];
  ASSERT_LT(first.t0, 0.5);
  EXPECT_NE(first.column_of(2.0), column(2.0));  // the uncropped axis puts 2 s elsewhere
  EXPECT_TRUE(testing::same_colour(testing::pixel(whole, first.column_of(2.0), first.axis_y + 2),
                                   axis_colour));
}
#endif

}  // namespace
}  // namespace maherp::timeline
