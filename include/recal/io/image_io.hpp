#pragma once
// PNG (and JPEG colour) images to and from recal's plain image buffers.
//
// Every reader checks the file before decoding it: a PNG's signature, chunk lengths and CRCs, its IHDR bit depth
// and colour type; so a truncated or corrupt file, an 8-bit PNG where depth or IR needs 16 bits, or a colour PNG
// where one channel is expected is a recal::Error naming the file and the problem, and the decoder never prints.
// All functions are thread-safe (no shared state).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "recal/core/image.hpp"

namespace recal {

/// Largest image the readers decode [pixels] (8192 x 8192); a larger header is refused before any allocation.
constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

/// What a PNG's IHDR chunk says.
struct PngHeader {
  int width = 0;
  int height = 0;
  int bit_depth = 0;   ///< bits per sample: 1, 2, 4, 8 or 16
  int color_type = 0;  ///< 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA
  int channels() const;
};

/// Validates the PNG structure of `file` (signature, every chunk's length and CRC, IHDR first, IEND last) and returns
/// its header; reads only the file, decodes nothing. Throws recal::Error naming the file.
PngHeader inspect_png(const std::filesystem::path& file);

/// Why `file` looks like an image its writer has not finished: a PNG that ends before its IEND chunk (empty, cut
/// in its signature, a chunk or before IEND) or a JPEG without its end-of-image marker, while nothing is wrong with
/// what is there; "truncated PNG (chunk IDAT at byte 33 extends past the end of the file)". A file cut short for
/// good looks the same. No value for a complete image, nor for one damaged in any other way (a bad signature, a CRC
/// mismatch), which the readers report. Reads the file, decodes nothing; throws recal::Error when it cannot be read.
std::optional<std::string> unfinished_image(const std::filesystem::path& file);

/// A 16-bit single-channel PNG (depth or IR). `role` names the image in messages ("depth", "IR").
Image<std::uint16_t> read_png16(const std::filesystem::path& file, const std::string& role = "16-bit");
/// 8-bit colour: PNG with 1, 3 or 4 channels (grey replicated, alpha dropped) or JPEG.
ColorImage read_color_image(const std::filesystem::path& file);
/// An 8-bit single-channel PNG (a mask).
GrayImage read_gray_png(const std::filesystem::path& file);

/// Encodes as PNG in memory.
std::string encode_png16(const Image<std::uint16_t>& image);
std::string encode_color_png(const ColorImage& image);
std::string encode_gray_png(const GrayImage& image);

/// Writes as PNG, replacing `file` atomically (readers never see a partial image). `durable` adds fsync.
void write_png16(const std::filesystem::path& file, const Image<std::uint16_t>& image, bool durable = false);
void write_color_png(const std::filesystem::path& file, const ColorImage& image, bool durable = false);
void write_gray_png(const std::filesystem::path& file, const GrayImage& image, bool durable = false);

}  // namespace recal
