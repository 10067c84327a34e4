// Drawing helpers: anti-aliased Hershey text, clipped fills and the PNG encoder.
#include "canvas.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "maherp/runtime/png.hpp"

namespace maherp::timeline::detail {

double ui_scale(int width) {
  return std::clamp(width / 1600.0, 0.75, 2.5);
}

std::tuple<font, font, font> chart_fonts(double ui, double title_scale) {
  const int thick = ui >= 1.6 ? 2 : 1;
  return {font{0.45 * ui, thick}, font{0.4 * ui, thick}, font{title_scale * ui, ui >= 1.2 ? 2 : 1}};
}

int scaled(double pixels, double ui) {
  return std::max(1, static_cast<int>(std::lround(pixels * ui)));
}

int to_px(double v) {
  if (!(v > -1e7)) return -10000000;  // also catches NaN
  if (v > 1e7) return 10000000;
  return static_cast<int>(std::lround(v));
}

cv::Size text_size(std::string_view text, font f) {
  int baseline = 0;
  return cv::getTextSize(std::string(text), cv::FONT_HERSHEY_SIMPLEX, f.scale, f.thickness,
                         &baseline);
}

int line_height(font f) {
  int baseline = 0;
  cv::Size s = cv::getTextSize("Ag", cv::FONT_HERSHEY_SIMPLEX, f.scale, f.thickness, &baseline);
  return s.height + baseline;
}

void draw_text(cv::Mat& img, std::string_view text, int x, int baseline, font f, rgb colour) {
  if (text.empty()) return;
  cv::putText(img, std::string(text), cv::Point(x, baseline), cv::FONT_HERSHEY_SIMPLEX, f.scale,
              bgr(colour), f.thickness, cv::LINE_AA);
}

bool draw_text_in(cv::Mat& img, std::string_view text, rect box, font f, rgb colour, int pad) {
  if (text.empty()) return false;
  cv::Size s = text_size(text, f);
  // Anti-aliased strokes reach about thickness pixels past the measured box.
  if (s.width + 2 * pad + 2 * f.thickness > box.width) return false;
  if (s.height + 2 + 2 * f.thickness > box.height) return false;
  int x = box.x + (box.width - s.width) / 2;
  int baseline = box.y + (box.height + s.height) / 2;
  draw_text(img, text, x, baseline, f, colour);
  return true;
}

std::string fit_text(std::string_view text, font f, int max_width) {
  if (text_size(text, f).width <= max_width) return std::string(text);
  std::string s(text);
  while (!s.empty()) {
    s.pop_back();
    std::string candidate = s + "..";
    if (text_size(candidate, f).width <= max_width) return candidate;
  }
  return {};
}

void draw_text_vertical(cv::Mat& img, std::string_view text, int cx, int cy, font f, rgb colour,
                        rgb bg) {
  if (text.empty()) return;
  int baseline = 0;
  cv::Size s =
      cv::getTextSize(std::string(text), cv::FONT_HERSHEY_SIMPLEX, f.scale, f.thickness, &baseline);
  cv::Mat patch(s.height + baseline + 4, s.width + 4, img.type(), bgr(bg));
  draw_text(patch, text, 2, 2 + s.height, f, colour);
  cv::Mat turned;
  cv::rotate(patch, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  int x = cx - turned.cols / 2, y = cy - turned.rows / 2;
  cv::Rect target(x, y, turned.cols, turned.rows);
  cv::Rect clipped = target & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.empty()) return;
  turned(cv::Rect(clipped.x - x, clipped.y - y, clipped.width, clipped.height))
      .copyTo(img(clipped));
}

void fill(cv::Mat& img, rect r, rgb colour) {
  cv::Rect clipped = cv::Rect(r.x, r.y, r.width, r.height) & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.empty()) return;
  img(clipped).setTo(bgr(colour));
}

void hline(cv::Mat& img, int x0, int x1, int y, rgb colour) {
  fill(img, {x0, y, x1 - x0, 1}, colour);
}

void vline(cv::Mat& img, int x, int y0, int y1, rgb colour) {
  fill(img, {x, y0, 1, y1 - y0}, colour);
}

result<std::string> encode_png(const cv::Mat& img) {
  if (img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3 && img.channels() != 4))
    return result<std::string>::fail("PNG encoding failed: not an 8-bit gray, BGR or BGRA image");
  const auto format = img.channels() == 1   ? runtime::pixel_format::gray
                      : img.channels() == 3 ? runtime::pixel_format::bgr
                                            : runtime::pixel_format::bgra;
  return runtime::encode_png(img.data, img.cols, img.rows, img.step[0], format);
}

std::string check_size(double width, double height) {
  if (!(width <= max_image_side) || !(height <= max_image_side)) {
    return fmt::format("the image would be {:.0f} x {:.0f} pixels, above the limit of {} per side",
                       width, height, max_image_side);
  }
  if (!(width >= 1) || !(height >= 1)) return "the image would be empty";
  return {};
}

}  // namespace maherp::timeline::detail
