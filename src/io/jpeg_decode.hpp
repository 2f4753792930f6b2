#pragma once
// JPEG decoding through libjpeg with its messages captured (internal to recal_io). libjpeg prints warnings about
// corrupt data ("Corrupt JPEG data: 13 extraneous bytes before marker 0xd9") on stderr and goes on with damaged
// pixels; here every warning or error is a recal::Error naming the file, and nothing is printed.

#include <string>

#include "recal/core/image.hpp"

namespace recal::io_detail {

/// Decodes a baseline or progressive JPEG (grey, YCbCr or RGB) to 8-bit RGB. Thread-safe.
ColorImage decode_jpeg_rgb(const std::string& bytes, const std::string& name);

}  // namespace recal::io_detail
