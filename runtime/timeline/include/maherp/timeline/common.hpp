// Plain types shared by every chart of maherp::timeline: colours, rectangles, results, limits.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "maherp/runtime/result.hpp"

namespace maherp::timeline {

// No chart is drawn larger than this many pixels on either side; a request above it is an error.
inline constexpr int max_image_side = 20000;
// Narrower charts cannot fit their margins and labels.
inline constexpr int min_image_width = 320;

struct rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const rgb&, const rgb&) = default;
};

// Pixel rectangle: columns [x, x + width), rows [y, y + height).
struct rect {
  int x = 0, y = 0, width = 0, height = 0;

  int right() const { return x + width; }
  int bottom() const { return y + height; }
  int centre_x() const { return x + width / 2; }
  int centre_y() const { return y + height / 2; }
  bool contains(int px, int py) const {
    return px >= x && px < right() && py >= y && py < bottom();
  }
  friend bool operator==(const rect&, const rect&) = default;
};

// A value or the sentence saying why there is none (bad request: too large, empty, ...): the
// runtime's one result type.
using runtime::result;

// A tick on an axis: its value (seconds, samples or data units), its pixel position along the
// axis and its text.
struct tick {
  double value = 0;
  int position = 0;
  std::string text;
};

}  // namespace maherp::timeline
