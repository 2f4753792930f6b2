#include "recal/core/frame.hpp"

#include <cstdint>
#include <cstdio>

namespace recal {

namespace {

// FNV-1a, 64-bit (Fowler, Noll, Vo): offset basis and prime of the published parameters.
constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

void hash_byte(std::uint64_t& h, std::uint8_t byte) {
  h ^= byte;
  h *= kFnvPrime;
}

void hash_u32(std::uint64_t& h, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) hash_byte(h, static_cast<std::uint8_t>(v >> shift));
}

void hash_image(std::uint64_t& h, const Image<std::uint16_t>& image) {
  hash_u32(h, static_cast<std::uint32_t>(image.width));
  hash_u32(h, static_cast<std::uint32_t>(image.height));
  for (const std::uint16_t p : image.pixels) {
    hash_byte(h, static_cast<std::uint8_t>(p));
    hash_byte(h, static_cast<std::uint8_t>(p >> 8));
  }
}

}  // namespace

std::string frame_checksum(const Frame& frame) {
  std::uint64_t h = kFnvOffsetBasis;
  hash_image(h, frame.depth);
  hash_byte(h, frame.ir ? 1 : 0);  // a frame without IR differs from one with an empty IR image
  if (frame.ir) hash_image(h, *frame.ir);
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return text;
}

}  // namespace recal
