#pragma once
// Byte-level pieces of the saved reference model (reference_model_file.cpp): a streaming 64-bit checksum fast
// enough to run over the whole file on every load, and a writer/reader of this machine's plain values and arrays
// that stream to and from the file, so that neither a save nor a load holds the file's bytes in memory beside the
// model (73 MB at 1280x1152). The reader never reads past its range: a corrupt count is an error, not a huge
// allocation.
//
// Thread-safety: plain values; a Checksum64, ByteWriter or ByteReader belongs to one thread.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "recal/core/error.hpp"

namespace recal {
class AtomicFileWriter;  // recal/io/atomic_file.hpp
}

namespace recal::detail {

/// Checksum of a byte stream fed in pieces of any size (the result depends on the bytes and `seed` only). Each
/// 8-byte word is multiplied into a state with a rotation so that a changed bit anywhere changes the result (not
/// cryptographic: it finds damage, not forgery); four states take every fourth word, so the four multiply chains
/// run side by side (about 4x the speed of one). At the end the states are folded together with the tail and the
/// length, and a final avalanche spreads every input bit over the word.
class Checksum64 {
 public:
  static constexpr std::uint64_t kDefaultSeed = 0x5265636131ULL;
  explicit Checksum64(std::uint64_t seed = kDefaultSeed) : lanes_{seed, seed + 1, seed + 2, seed + 3} {}

  void update(std::string_view bytes);
  std::uint64_t digest() const;

 private:
  static constexpr std::size_t kBlock = 32;  ///< one word per lane
  void mix_block(const char* block);
  std::uint64_t lanes_[4];
  std::uint64_t length_ = 0;
  char pending_[kBlock] = {};
  std::size_t pending_size_ = 0;
};

/// Checksum64 of `bytes` in one piece, continuing from `seed` (a previous checksum chains pieces of a key).
inline std::uint64_t checksum64(std::string_view bytes, std::uint64_t seed = Checksum64::kDefaultSeed) {
  Checksum64 c(seed);
  c.update(bytes);
  return c.digest();
}

/// Plain values, and sections (a u64 byte count, then the bytes), into memory or streamed into a file.
class ByteWriter {
 public:
  /// Into memory: bytes() holds what was written.
  ByteWriter() = default;
  /// Into `file`, from its current end; small values are gathered and large sections written straight through.
  /// flush() before writing to the file by other means or committing it.
  explicit ByteWriter(AtomicFileWriter& file) : file_(&file) {}

  template <typename T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    raw(&v, sizeof(T));
  }
  void section(const void* data, std::size_t size) {
    value<std::uint64_t>(size);
    raw(data, size);
  }
  void text(std::string_view s) { section(s.data(), s.size()); }
  /// Bytes without a count.
  void raw(const void* data, std::size_t size);
  void flush();
  /// Checksum64 of everything written so far.
  std::uint64_t checksum() const { return checksum_.digest(); }
  /// In memory: what was written. Into a file: what was not flushed yet.
  const std::string& bytes() const { return bytes_; }

 private:
  AtomicFileWriter* file_ = nullptr;
  std::string bytes_;
  Checksum64 checksum_;
};

/// Reads what a ByteWriter wrote, from memory or from a range of an open file. Every failure names the file.
class ByteReader {
 public:
  /// From `bytes` (valid while the reader is). `context` names the file in errors.
  ByteReader(std::string_view bytes, std::string context);
  /// From bytes [begin, end) of the open file `fd`, read with pread (the descriptor's offset is not used, so
  /// readers of one descriptor do not disturb each other).
  ByteReader(int fd, std::uint64_t begin, std::uint64_t end, std::string context);

  template <typename T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    T v;
    read(&v, sizeof(T));
    return v;
  }
  /// A section's byte count, checked against what is left.
  std::uint64_t section_size() { return count(1); }
  std::string text();
  /// A count of elements of `element_size` bytes that the rest of the range can hold.
  std::uint64_t count(std::size_t element_size);
  /// The next `size` bytes into `out`.
  void read(void* out, std::size_t size);
  bool at_end() const { return position_ == end_; }
  std::uint64_t remaining() const { return end_ - position_; }
  /// Checksum64 of everything read so far.
  std::uint64_t checksum() const { return checksum_.digest(); }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::string_view memory_;  ///< in memory: the bytes; from a file: empty
  int fd_ = -1;
  std::uint64_t position_ = 0;  ///< offset of the next byte: in memory_, or in the file
  std::uint64_t end_ = 0;
  std::string buffer_;  ///< from a file: bytes read ahead, [buffered_from_, buffered_from_ + buffer_.size())
  std::uint64_t buffered_from_ = 0;
  std::string context_;
  Checksum64 checksum_;
};

}  // namespace recal::detail
