// PNG encoding of 8-bit images, through libpng. The charts and the arm preview use it instead of
// OpenCV's image codecs, whose libraries (GDAL, GDCM and others) cost every run of the tool tens
// of milliseconds of start-up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "maherp/runtime/result.hpp"

namespace maherp::runtime {

enum class pixel_format : std::uint8_t {
  gray,  // 1 byte per pixel
  bgr,   // 3 bytes per pixel, blue first (OpenCV's order)
  bgra,  // 4 bytes per pixel
};

// Encodes `height` rows of `width` pixels; row r starts at pixels + r * row_bytes. Fails (with a
// message, never by exception) for an empty image, a row_bytes smaller than a row, sizes libpng
// refuses (above 1,000,000 pixels per side), or when memory runs out. Deterministic: the same
// pixels give the same bytes. The value is the PNG file.
result<std::string> encode_png(const std::uint8_t* pixels, int width, int height,
                               std::size_t row_bytes, pixel_format format);

}  // namespace maherp::runtime
