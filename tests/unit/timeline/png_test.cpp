// runtime::encode_png against OpenCV's PNG decoder: every pixel back exactly, for gray, BGR and
// BGRA, with rows padded beyond the image (a sub-image of a larger one); bad layouts are errors.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "maherp/runtime/png.hpp"

namespace {

using maherp::runtime::encode_png;
using maherp::runtime::pixel_format;

cv::Mat decode_unchanged(const std::string& png) {
  const std::vector<unsigned char> buf(png.begin(), png.end());
  return cv::imdecode(buf, cv::IMREAD_UNCHANGED);
}

cv::Mat random_image(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  std::mt19937 rng(seed);
  for (int r = 0; r < rows; ++r)
    for (std::size_t b = 0; b < static_cast<std::size_t>(cols) * m.elemSize(); ++b)
      m.ptr<unsigned char>(r)[b] = static_cast<unsigned char>(rng() % 4 == 0 ? rng() : 200);
  return m;
}

TEST(Png, RoundTripsEveryPixel) {
  const struct {
    int type;
    pixel_format format;
  } cases[] = {
      {CV_8UC1, pixel_format::gray}, {CV_8UC3, pixel_format::bgr}, {CV_8UC4, pixel_format::bgra}};
  unsigned seed = 1;
  for (const auto& c : cases)
    for (const auto [rows, cols] : {std::pair{1, 1}, {3, 7}, {64, 33}, {200, 301}}) {
      // a sub-image, so that rows are padded
      const cv::Mat big = random_image(rows + 4, cols + 9, c.type, seed++);
      const cv::Mat img = big(cv::Rect(5, 2, cols, rows));
      ASSERT_FALSE(img.isContinuous() && rows > 1);
      const auto png = encode_png(img.data, img.cols, img.rows, img.step[0], c.format);
      ASSERT_TRUE(png.ok()) << png.error();
      ASSERT_EQ(png.value->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
      const cv::Mat back = decode_unchanged(*png.value);
      ASSERT_EQ(back.type(), c.type);
      ASSERT_EQ(back.size(), img.size());
      EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0) << rows << "x" << cols;
      // deterministic
      EXPECT_EQ(encode_png(img.data, img.cols, img.rows, img.step[0], c.format).value, png.value);
    }
}

TEST(Png, RejectsBadLayouts) {
  std::vector<std::uint8_t> pixels(300, 7);
  EXPECT_FALSE(encode_png(pixels.data(), 0, 5, 30, pixel_format::gray).ok());
  EXPECT_FALSE(encode_png(pixels.data(), 5, 0, 30, pixel_format::gray).ok());
  EXPECT_FALSE(encode_png(pixels.data(), 10, 3, 29, pixel_format::bgr).ok());  // row < 30 bytes
  EXPECT_FALSE(encode_png(nullptr, 10, 3, 30, pixel_format::bgr).ok());
  const auto ok = encode_png(pixels.data(), 10, 3, 30, pixel_format::bgr);
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(ok.error().empty());
  EXPECT_FALSE(ok.value->empty());
}

}  // namespace
