#pragma once
// Byte-level pieces of the saved reference model (reference_model_file.cpp): a 64-bit checksum fast enough to run
// over the whole ~15 MB file on every load, and a writer/reader of little-endian plain values and arrays whose
// reader never reads past its buffer (a corrupt count is an error, not a huge allocation).
//
// Thread-safety: plain values; a ByteWriter or ByteReader belongs to one thread.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "recal/core/error.hpp"

namespace recal::detail {

/// Checksum of `bytes`, continuing from `seed`. Eight bytes per step, each multiplied into the state with a
/// rotation so that a changed bit anywhere changes the result (not cryptographic: it finds damage, not forgery);
/// the tail and the length are mixed in at the end, and the final avalanche spreads every input bit over the word.
inline std::uint64_t checksum64(std::string_view bytes, std::uint64_t seed = 0x5265636131ULL) {
  constexpr std::uint64_t kMultiplier = 0x9E3779B97F4A7C15ULL;  // 2^64 / golden ratio, odd
  auto rotate = [](std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); };
  std::uint64_t h = seed ^ (bytes.size() * kMultiplier);
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t word;
    std::memcpy(&word, bytes.data() + i, 8);
    h = rotate(h ^ (word * kMultiplier), 29) * kMultiplier;
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, bytes.data() + i, bytes.size() - i);
  h = rotate(h ^ (tail * kMultiplier), 29) * kMultiplier;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return h;
}

class ByteWriter {
 public:
  template <typename T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  /// A byte count, then the bytes.
  void section(const void* data, std::size_t size) {
    value<std::uint64_t>(size);
    bytes_.append(static_cast<const char*>(data), size);
  }
  void text(const std::string& s) { section(s.data(), s.size()); }
  const std::string& bytes() const { return bytes_; }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  /// `context` names the file in errors.
  ByteReader(std::string_view bytes, std::string context) : bytes_(bytes), context_(std::move(context)) {}

  template <typename T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  /// What ByteWriter::section wrote, without a copy (valid while the buffer is).
  std::string_view section() {
    const auto n = static_cast<std::size_t>(count(1));
    return std::string_view(take(n), n);
  }
  std::string text() { return std::string(section()); }
  /// A count of elements of `element_size` bytes that the rest of the buffer can hold.
  std::uint64_t count(std::size_t element_size) {
    const auto n = value<std::uint64_t>();
    if (element_size > 0 && n > (bytes_.size() - position_) / element_size) fail("a count runs past the end");
    return n;
  }
  bool at_end() const { return position_ == bytes_.size(); }
  std::size_t remaining() const { return bytes_.size() - position_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(context_, "damaged saved reference model: " + what + " (at byte " + std::to_string(position_) + ")");
  }

 private:
  const char* take(std::size_t n) {
    if (n > bytes_.size() - position_) fail("it ends early");
    const char* p = bytes_.data() + position_;
    position_ += n;
    return p;
  }
  std::string_view bytes_;
  std::size_t position_ = 0;
  std::string context_;
};

}  // namespace recal::detail
