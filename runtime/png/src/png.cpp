// PNG encoding with libpng's write API. libpng reports errors by longjmp, so the function that
// calls setjmp holds only trivially destructible locals, and the output grows in a string owned
// by the caller.
#include "maherp/runtime/png.hpp"

#include <png.h>

#include <csetjmp>
#include <cstring>
#include <new>

namespace maherp::runtime {
namespace {

struct error_state {
  char message[200];
};

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  auto* e = static_cast<error_state*>(png_get_error_ptr(png));
  std::strncpy(e->message, message ? message : "unknown libpng error", sizeof e->message - 1);
  e->message[sizeof e->message - 1] = '\0';
  std::longjmp(png_jmpbuf(png), 1);
}

void on_warning(png_structp, png_const_charp) {}

void on_write(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  try {
    out->append(reinterpret_cast<const char*>(data), size);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}

void on_flush(png_structp) {}

bool encode(std::string* out, error_state* error, const std::uint8_t* pixels, png_uint_32 width,
            png_uint_32 height, std::size_t row_bytes, int colour_type, bool bgr) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, on_write, on_flush);
  png_set_IHDR(png, info, width, height, 8, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Charts are large flat areas: without row filters and at deflate level 3 the 10-minute chart
  // of bench_timeline encodes 2.5 times faster than with libpng's adaptive filters, for a file
  // a fifth larger.
  png_set_compression_level(png, 3);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_write_info(png, info);
  if (bgr) png_set_bgr(png);
  for (png_uint_32 r = 0; r < height; ++r)
    png_write_row(png, pixels + static_cast<std::size_t>(r) * row_bytes);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

result<std::string> encode_png(const std::uint8_t* pixels, int width, int height,
                               std::size_t row_bytes, pixel_format format) {
  using encoded = result<std::string>;
  const int channels = format == pixel_format::gray ? 1 : format == pixel_format::bgr ? 3 : 4;
  if (width < 1 || height < 1) {
    return encoded::fail("PNG encoding: the image is empty");
  }
  if (pixels == nullptr || row_bytes < static_cast<std::size_t>(width) * channels) {
    return encoded::fail("PNG encoding: bad row layout");
  }
  const int colour_type = format == pixel_format::gray  ? PNG_COLOR_TYPE_GRAY
                          : format == pixel_format::bgr ? PNG_COLOR_TYPE_RGB
                                                        : PNG_COLOR_TYPE_RGBA;
  error_state error{};
  std::string bytes;
  try {
    bytes.reserve(static_cast<std::size_t>(height) * row_bytes / 8 + 1024);
  } catch (const std::bad_alloc&) {
    return encoded::fail("PNG encoding: out of memory");
  }
  if (!encode(&bytes, &error, pixels, static_cast<png_uint_32>(width),
              static_cast<png_uint_32>(height), row_bytes, colour_type,
              format != pixel_format::gray)) {
    return encoded::fail(std::string("PNG encoding: ") +
                         (error.message[0] != '\0' ? error.message : "libpng could not start"));
  }
  return encoded::ok(std::move(bytes));
}

}  // namespace maherp::runtime
