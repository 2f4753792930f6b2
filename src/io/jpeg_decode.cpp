#include "jpeg_decode.hpp"

// jpeglib.h needs FILE and size_t declared first.
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <jpeglib.h>

#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"

namespace recal::io_detail {
namespace {

// libjpeg's error manager, extended with the jump back out of the decoder and the first message it wanted to print.
struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf escape;
  char message[JMSG_LENGTH_MAX] = {0};
  bool failed = false;
};

void remember(j_common_ptr info) {
  auto* manager = reinterpret_cast<ErrorManager*>(info->err);
  if (!manager->failed) (*info->err->format_message)(info, manager->message);
  manager->failed = true;
}

// Fatal errors: libjpeg must not return to the caller, so control jumps back to decode().
[[noreturn]] void on_error(j_common_ptr info) {
  remember(info);
  std::longjmp(reinterpret_cast<ErrorManager*>(info->err)->escape, 1);
}

// Level -1 is a warning about corrupt data (the decoder would go on with damaged pixels); higher levels are traces.
void on_message(j_common_ptr info, int level) {
  if (level < 0) remember(info);
}

// Runs the decoder; false when libjpeg failed or warned. No C++ object with a destructor lives in this frame
// across the setjmp, as longjmp would skip it.
bool decode(const std::string& bytes, ColorImage& image, ErrorManager& errors) {
  jpeg_decompress_struct info;
  info.err = jpeg_std_error(&errors.base);
  errors.base.error_exit = on_error;
  errors.base.emit_message = on_message;
  if (setjmp(errors.escape)) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&info, TRUE);
  if (static_cast<std::int64_t>(info.image_width) * info.image_height > kMaxImagePixels) {
    std::snprintf(errors.message, sizeof errors.message, "%ux%u pixels, larger than recal reads", info.image_width,
                  info.image_height);
    jpeg_destroy_decompress(&info);
    return false;
  }
  info.out_color_space = JCS_RGB;
  jpeg_start_decompress(&info);
  if (info.output_components != 3 || errors.failed) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  image = ColorImage(static_cast<int>(info.output_width), static_cast<int>(info.output_height));
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = image.pixels[image.index(0, static_cast<int>(info.output_scanline))].data();
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return !errors.failed;
}

}  // namespace

ColorImage decode_jpeg_rgb(const std::string& bytes, const std::string& name) {
  ErrorManager errors;
  ColorImage image;
  if (!decode(bytes, image, errors)) {
    throw Error(name, std::string("unreadable JPEG (") + (errors.message[0] ? errors.message : "not RGB or grey") +
                          ")");
  }
  return image;
}

}  // namespace recal::io_detail
