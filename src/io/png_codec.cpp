#include "png_codec.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "recal/core/error.hpp"

namespace recal::io_detail {
namespace {

// Where libpng's first complaint goes, and the jump back out of it.
struct Failure {
  char message[256] = {0};
  bool failed = false;
};

void remember(png_structp png, png_const_charp message) {
  auto* failure = static_cast<Failure*>(png_get_error_ptr(png));
  if (!failure->failed) std::snprintf(failure->message, sizeof failure->message, "%s", message);
  failure->failed = true;
}

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  remember(png, message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}  // benign (e.g. an unknown ancillary chunk): the pixels are whole

struct Source {
  const std::uint8_t* data;
  std::size_t size, at;
};

void read_from(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<Source*>(png_get_io_ptr(png));
  if (source->size - source->at < count) png_error(png, "truncated PNG data");
  std::memcpy(out, source->data + source->at, count);
  source->at += count;
}

void write_to(png_structp png, png_bytep data, png_size_t count) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), count);
}

void flush(png_structp) {}

// Runs the decoder into `out` (sized by the caller, like `rows`); false when libpng failed. No C++ object with a
// destructor lives in this frame across the setjmp, as longjmp would skip it.
bool decode(Source& source, DecodedPng& out, png_bytep* rows, bool rgb, Failure& failure) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &failure, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    return false;
  }
  png_set_read_fn(png, &source, read_from);
  png_read_info(png, info);
  if (static_cast<int>(png_get_image_width(png, info)) != out.width ||
      static_cast<int>(png_get_image_height(png, info)) != out.height) {
    png_error(png, "image size differs from its header");
  }
  if (rgb) {
    png_set_palette_to_rgb(png);
    png_set_expand_gray_1_2_4_to_8(png);
    png_set_gray_to_rgb(png);
    png_set_strip_alpha(png);
    png_set_strip_16(png);
  } else if (out.bit_depth == 16) {
    png_set_swap(png);  // PNG stores 16-bit samples big-endian
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const std::size_t row_bytes = static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.channels) *
                                static_cast<std::size_t>(out.bit_depth / 8);
  if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unexpected pixel layout");
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool encode(const std::uint8_t* pixels, int width, int height, int channels, int bit_depth, std::string& out,
            png_bytep* rows, Failure& failure) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &out, write_to, flush);
  png_set_compression_level(png, 1);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) *
                                static_cast<std::size_t>(bit_depth / 8);
  for (int v = 0; v < height; ++v) rows[v] = const_cast<png_bytep>(pixels + static_cast<std::size_t>(v) * row_bytes);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

DecodedPng decode_png(const std::string& bytes, const std::string& name, int width, int height, int bit_depth,
                      bool rgb) {
  DecodedPng out;
  out.width = width;
  out.height = height;
  out.channels = rgb ? 3 : 1;
  out.bit_depth = !rgb && bit_depth == 16 ? 16 : 8;
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(out.channels) *
                                static_cast<std::size_t>(out.bit_depth / 8);
  out.pixels.resize(row_bytes * static_cast<std::size_t>(height));
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t v = 0; v < rows.size(); ++v) rows[v] = out.pixels.data() + v * row_bytes;
  Source source{reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), 0};
  Failure failure;
  if (!decode(source, out, rows.data(), rgb, failure)) {
    throw Error(name, std::string("cannot decode the image: ") + (failure.failed ? failure.message : "out of memory"));
  }
  return out;
}

std::string encode_png(const std::uint8_t* pixels, int width, int height, int channels, int bit_depth,
                       const char* what) {
  std::string out;
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  Failure failure;
  if (!encode(pixels, width, height, channels, bit_depth, out, rows.data(), failure)) {
    throw Error(std::string("cannot encode ") + what + " as PNG: " +
                    (failure.failed ? failure.message : "out of memory"),
                ErrorKind::kRuntime);
  }
  return out;
}

}  // namespace recal::io_detail
