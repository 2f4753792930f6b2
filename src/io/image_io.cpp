#include "recal/io/image_io.hpp"

#include <array>
#include <cstring>
#include <string_view>
#include <vector>

#include "file_bytes.hpp"
#include "jpeg_decode.hpp"
#include "png_codec.hpp"
#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// CRC-32 of the PNG specification (ISO 3309 polynomial, reflected), over chunk type and data.
std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc = 0xffffffffu) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xffu] ^ (crc >> 8);
  return crc;
}

std::uint32_t big_endian_u32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

// Walks every chunk so that a damaged file is reported here, in words, instead of by libpng on stderr. With
// `cut_short_because`, a file that ends too early while nothing is wrong with what is there (what a reader sees of
// a PNG its writer is still writing) is not an error: the reason is stored there and the walk returns.
PngHeader check_png(const std::string& bytes, const std::string& name, std::string* cut_short_because = nullptr) {
  PngHeader header;
  const auto cut_short = [&](const std::string& what) {
    if (!cut_short_because) throw Error(name, what);
    *cut_short_because = what;
    return header;
  };
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < kPngSignature.size() && std::memcmp(data, kPngSignature.data(), bytes.size()) == 0) {
    return cut_short(bytes.empty() ? "empty file, expected a PNG image" : "truncated PNG (in its signature)");
  }
  if (std::memcmp(data, kPngSignature.data(), kPngSignature.size()) != 0) {
    throw Error(name, "not a PNG file (bad signature)");
  }
  std::size_t offset = kPngSignature.size();
  bool first = true, seen_idat = false, seen_iend = false;
  while (offset < bytes.size()) {
    if (seen_iend) break;  // bytes after IEND are ignored, as decoders do
    if (bytes.size() - offset < 12) {
      return cut_short("truncated PNG (incomplete chunk header at byte " + std::to_string(offset) + ")");
    }
    const std::uint32_t length = big_endian_u32(data + offset);
    const std::string type(bytes.data() + offset + 4, 4);
    if (length > 0x7fffffffu) throw Error(name, "corrupt PNG (chunk " + type + " at byte " + std::to_string(offset) +
                                                    " claims " + std::to_string(length) + " bytes)");
    if (bytes.size() - offset - 12 < length) {
      return cut_short("truncated PNG (chunk " + type + " at byte " + std::to_string(offset) +
                       " extends past the end of the file)");
    }
    const std::uint32_t stored_crc = big_endian_u32(data + offset + 8 + length);
    if ((crc32(data + offset + 4, length + 4) ^ 0xffffffffu) != stored_crc) {
      throw Error(name, "corrupt PNG (CRC mismatch in chunk " + type + " at byte " + std::to_string(offset) + ")");
    }
    if (first) {
      if (type != "IHDR" || length != 13) throw Error(name, "corrupt PNG (first chunk is not a 13-byte IHDR)");
      const unsigned char* ihdr = data + offset + 8;
      header.width = static_cast<int>(big_endian_u32(ihdr));
      header.height = static_cast<int>(big_endian_u32(ihdr + 4));
      header.bit_depth = ihdr[8];
      header.color_type = ihdr[9];
      if (header.width <= 0 || header.height <= 0) throw Error(name, "corrupt PNG (zero or negative image size)");
      // Checked before anything is allocated: a few bytes of IHDR can claim gigabytes of pixels.
      if (static_cast<std::int64_t>(header.width) * header.height > kMaxImagePixels) {
        throw Error(name, "PNG of " + std::to_string(header.width) + "x" + std::to_string(header.height) +
                              " pixels is larger than recal reads (" + std::to_string(kMaxImagePixels) + " pixels)");
      }
      first = false;
    }
    if (type == "IDAT") seen_idat = true;
    if (type == "IEND") seen_iend = true;
    offset += 12 + length;
  }
  if (first) return cut_short("truncated PNG (no IHDR chunk)");
  if (!seen_idat && !seen_iend) return cut_short("truncated PNG (no image data)");
  if (!seen_idat) throw Error(name, "corrupt PNG (no image data)");
  if (!seen_iend) return cut_short("truncated PNG (no IEND chunk: the file was cut short)");
  return header;
}

std::string describe(const PngHeader& h) {
  static const char* const kinds[] = {"grey", "?", "RGB", "palette", "grey+alpha", "?", "RGBA"};
  const char* kind = h.color_type >= 0 && h.color_type <= 6 ? kinds[h.color_type] : "?";
  return std::to_string(h.bit_depth) + "-bit " + kind;
}

template <typename Pixel>
void check_not_empty(const Image<Pixel>& image, const char* what) {
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != image.size() ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw Error(std::string("cannot encode ") + what + ": empty image or pixel count != width x height",
                ErrorKind::kUsage);
  }
}

bool is_jpeg(const std::string& bytes) {
  return bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xff &&
         static_cast<unsigned char>(bytes[1]) == 0xd8 && static_cast<unsigned char>(bytes[2]) == 0xff;
}

// A JPEG ends with the EOI marker; a file cut short would make libjpeg fill in grey.
bool jpeg_ends(const std::string& bytes) {
  return bytes.size() >= 4 && static_cast<unsigned char>(bytes[bytes.size() - 2]) == 0xff &&
         static_cast<unsigned char>(bytes[bytes.size() - 1]) == 0xd9;
}

}  // namespace

int PngHeader::channels() const {
  switch (color_type) {
    case 0: return 1;
    case 2: return 3;
    case 3: return 3;
    case 4: return 2;
    case 6: return 4;
    default: return 0;
  }
}

PngHeader inspect_png(const fs::path& file) { return check_png(io_detail::read_file_bytes(file), file.string()); }

std::optional<std::string> unfinished_image(const fs::path& file) {
  const std::string bytes = io_detail::read_file_bytes(file);
  if (is_jpeg(bytes)) {
    if (jpeg_ends(bytes)) return std::nullopt;
    return std::string("truncated JPEG (no end-of-image marker)");
  }
  std::string cut_short;
  try {
    check_png(bytes, file.string(), &cut_short);
  } catch (const Error&) {
    return std::nullopt;  // damaged otherwise: the readers report it
  }
  if (cut_short.empty()) return std::nullopt;
  return cut_short;
}

Image<std::uint16_t> read_png16(const fs::path& file, const std::string& role) {
  const std::string name = file.string();
  const std::string bytes = io_detail::read_file_bytes(file);
  const PngHeader header = check_png(bytes, name);
  if (header.bit_depth != 16 || header.color_type != 0) {
    throw Error(name, "expected a 16-bit single-channel PNG for " + role + ", got " + describe(header) +
                          (header.bit_depth == 8 ? " (an 8-bit image cannot hold raw depth or IR values)" : ""));
  }
  const io_detail::DecodedPng png = io_detail::decode_png(bytes, name, header.width, header.height, 16, false);
  Image<std::uint16_t> image(png.width, png.height);
  std::memcpy(image.pixels.data(), png.pixels.data(), png.pixels.size());
  return image;
}

ColorImage read_color_image(const fs::path& file) {
  const std::string name = file.string();
  const std::string bytes = io_detail::read_file_bytes(file);
  if (is_jpeg(bytes)) {
    if (!jpeg_ends(bytes)) throw Error(name, "truncated JPEG (no end-of-image marker)");
    // libjpeg directly rather than through OpenCV, which lets libjpeg print its warnings on corrupt data.
    return io_detail::decode_jpeg_rgb(bytes, name);
  }
  const PngHeader header = check_png(bytes, name);
  if (header.bit_depth != 8) {
    throw Error(name, "expected an 8-bit colour image, got " + describe(header));
  }
  const io_detail::DecodedPng png = io_detail::decode_png(bytes, name, header.width, header.height, 8, true);
  ColorImage image(png.width, png.height);
  std::memcpy(image.pixels.data(), png.pixels.data(), png.pixels.size());
  return image;
}

GrayImage read_gray_png(const fs::path& file) {
  const std::string name = file.string();
  const std::string bytes = io_detail::read_file_bytes(file);
  const PngHeader header = check_png(bytes, name);
  if (header.bit_depth != 8 || header.color_type != 0) {
    throw Error(name, "expected an 8-bit single-channel PNG, got " + describe(header));
  }
  const io_detail::DecodedPng png = io_detail::decode_png(bytes, name, header.width, header.height, 8, false);
  GrayImage image(png.width, png.height);
  std::memcpy(image.pixels.data(), png.pixels.data(), png.pixels.size());
  return image;
}

std::string encode_png16(const Image<std::uint16_t>& image) {
  check_not_empty(image, "a 16-bit image");
  return io_detail::encode_png(reinterpret_cast<const std::uint8_t*>(image.pixels.data()), image.width, image.height,
                               1, 16, "a 16-bit image");
}

std::string encode_color_png(const ColorImage& image) {
  check_not_empty(image, "a colour image");
  return io_detail::encode_png(image.pixels.front().data(), image.width, image.height, 3, 8, "a colour image");
}

std::string encode_gray_png(const GrayImage& image) {
  check_not_empty(image, "a grey image");
  return io_detail::encode_png(image.pixels.data(), image.width, image.height, 1, 8, "a grey image");
}

void write_png16(const fs::path& file, const Image<std::uint16_t>& image, bool durable) {
  write_file_atomically(file, encode_png16(image), durable);
}

void write_color_png(const fs::path& file, const ColorImage& image, bool durable) {
  write_file_atomically(file, encode_color_png(image), durable);
}

void write_gray_png(const fs::path& file, const GrayImage& image, bool durable) {
  write_file_atomically(file, encode_gray_png(image), durable);
}

}  // namespace recal
