#pragma once
// PNG decoding and encoding through libpng (internal to recal_io): depth and IR as 16-bit grey, colour as 8-bit
// RGB, masks and previews as 8-bit grey. libpng reports through longjmp; here every failure is a recal::Error naming
// the file, and nothing is printed.

#include <cstdint>
#include <string>
#include <vector>

namespace recal::io_detail {

/// Pixels of a PNG, rows packed top to bottom; 16-bit samples in the host's byte order.
struct DecodedPng {
  int width = 0, height = 0;
  int channels = 0;        ///< 1 (grey) or 3 (RGB)
  int bit_depth = 0;       ///< 8 or 16
  std::vector<std::uint8_t> pixels;
};

/// Decodes `bytes`, already checked to be a whole PNG of `width` x `height` with samples of `bit_depth` (its
/// header, inspect_png). `rgb`: an 8-bit PNG of any colour type (grey, RGB, palette, with or without alpha) becomes
/// 8-bit RGB, alpha dropped; otherwise a grey PNG stays grey at its own depth (8 or 16 bits). Throws recal::Error
/// naming `name` when libpng cannot decode it.
DecodedPng decode_png(const std::string& bytes, const std::string& name, int width, int height, int bit_depth,
                      bool rgb);

/// Encodes `channels` (1 grey, 3 RGB) samples of `bit_depth` (8, or 16 in the host's byte order) per pixel, rows
/// packed, at zlib level 1 (on a Kinect-like 512x424 depth frame 7 % larger than level 3 and 1.6x faster to write:
/// frames are written far more often than disk space is short). `what` names the image in errors.
std::string encode_png(const std::uint8_t* pixels, int width, int height, int channels, int bit_depth,
                       const char* what);

}  // namespace recal::io_detail
