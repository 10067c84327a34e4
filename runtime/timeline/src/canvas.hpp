// Internal drawing helpers over cv::Mat shared by the charts: text, fills, rotated text, PNG.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <string_view>
#include <tuple>

#include "maherp/timeline/common.hpp"

namespace maherp::timeline::detail {

// Hershey simplex at a scale and stroke thickness; always drawn anti-aliased.
struct font {
  double scale = 0.45;
  int thickness = 1;
};

// Sizes of the UI relative to a 1600 px wide chart, bounded so text stays readable.
double ui_scale(int width);
// The fonts of every chart at UI scale `ui`: body text, small print and the title (its size
// relative to the UI scale given; strokes thicken on large charts).
std::tuple<font, font, font> chart_fonts(double ui, double title_scale = 0.6);
int scaled(double pixels, double ui);

// Rounds and clamps a coordinate so that a huge or non-finite value never overflows an int.
int to_px(double v);

inline cv::Scalar bgr(rgb c) {
  return cv::Scalar(c.b, c.g, c.r);
}

// Width and height (cap height, without descenders) of `text`.
cv::Size text_size(std::string_view text, font f);
// Height of a line of text including descenders (for layout).
int line_height(font f);

// `text` with its left end at x and its baseline at y.
void draw_text(cv::Mat& img, std::string_view text, int x, int baseline, font f, rgb colour);
// `text` centred in `box` (vertically by cap height); returns false and draws nothing when it
// does not fit with `pad` pixels to spare on each side.
bool draw_text_in(cv::Mat& img, std::string_view text, rect box, font f, rgb colour, int pad);
// `text` shortened with ".." so that it is at most max_width pixels wide (may become "").
std::string fit_text(std::string_view text, font f, int max_width);
// `text` turned a quarter counter-clockwise (it reads bottom to top), its box centred on (cx, cy)
// and painted over `bg`.
void draw_text_vertical(cv::Mat& img, std::string_view text, int cx, int cy, font f, rgb colour,
                        rgb bg);

// Fills `r` clipped to the image.
void fill(cv::Mat& img, rect r, rgb colour);
void hline(cv::Mat& img, int x0, int x1, int y, rgb colour);  // columns [x0, x1)
void vline(cv::Mat& img, int x, int y0, int y1, rgb colour);  // rows [y0, y1)

// PNG bytes of a BGR image; deterministic.
result<std::string> encode_png(const cv::Mat& img);

// Checks a requested size against the bounds; returns an error sentence or "".
std::string check_size(double width, double height);

}  // namespace maherp::timeline::detail
