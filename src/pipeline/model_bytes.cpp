#include "model_bytes.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "recal/io/atomic_file.hpp"

namespace recal::detail {

namespace {

constexpr std::uint64_t kMultiplier = 0x9E3779B97F4A7C15ULL;  // 2^64 / golden ratio, odd
// Values gathered before a write, and sections from this size on written straight through (no copy).
constexpr std::size_t kGather = 1 << 16;

std::uint64_t rotate(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

std::uint64_t mix(std::uint64_t h, std::uint64_t word) { return rotate(h ^ (word * kMultiplier), 29) * kMultiplier; }

}  // namespace

void Checksum64::mix_block(const char* block) {
  for (int k = 0; k < 4; ++k) {
    std::uint64_t word;
    std::memcpy(&word, block + 8 * k, 8);
    lanes_[k] = mix(lanes_[k], word);
  }
}

void Checksum64::update(std::string_view bytes) {
  if (bytes.empty()) return;  // an empty array's data() may be null, which memcpy must not be given
  length_ += bytes.size();
  std::size_t i = 0;
  if (pending_size_ > 0) {
    i = std::min(bytes.size(), kBlock - pending_size_);
    std::memcpy(pending_ + pending_size_, bytes.data(), i);
    pending_size_ += i;
    if (pending_size_ < kBlock) return;
    mix_block(pending_);
    pending_size_ = 0;
  }
  for (; i + kBlock <= bytes.size(); i += kBlock) mix_block(bytes.data() + i);
  pending_size_ = bytes.size() - i;
  std::memcpy(pending_, bytes.data() + i, pending_size_);
}

std::uint64_t Checksum64::digest() const {
  std::uint64_t h = lanes_[0];
  for (int k = 1; k < 4; ++k) h = mix(h, lanes_[k]);
  char tail[kBlock] = {};
  std::memcpy(tail, pending_, pending_size_);
  for (std::size_t k = 0; k < pending_size_; k += 8) {
    std::uint64_t word;
    std::memcpy(&word, tail + k, 8);
    h = mix(h, word);
  }
  h = mix(h, length_);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return h;
}

void ByteWriter::raw(const void* data, std::size_t size) {
  if (size == 0) return;  // an empty array's data() may be null
  const std::string_view bytes(static_cast<const char*>(data), size);
  checksum_.update(bytes);
  if (file_ && size >= kGather) {
    flush();
    file_->write(bytes);
    return;
  }
  bytes_.append(bytes);
  if (file_ && bytes_.size() >= kGather) flush();
}

void ByteWriter::flush() {
  if (!file_ || bytes_.empty()) return;
  file_->write(bytes_);
  bytes_.clear();
}

ByteReader::ByteReader(std::string_view bytes, std::string context)
    : memory_(bytes), end_(bytes.size()), context_(std::move(context)) {}

ByteReader::ByteReader(int fd, std::uint64_t begin, std::uint64_t end, std::string context)
    : fd_(fd), position_(begin), end_(std::max(begin, end)), buffered_from_(begin), context_(std::move(context)) {}

std::string ByteReader::text() {
  std::string s(static_cast<std::size_t>(section_size()), '\0');
  read(s.data(), s.size());
  return s;
}

std::uint64_t ByteReader::count(std::size_t element_size) {
  const auto n = value<std::uint64_t>();
  if (element_size > 0 && n > remaining() / element_size) fail("a count runs past the end");
  return n;
}

void ByteReader::read(void* out, std::size_t size) {
  if (size > remaining()) fail("it ends early");
  char* dst = static_cast<char*>(out);
  if (fd_ < 0) {
    if (size > 0) std::memcpy(dst, memory_.data() + position_, size);
    position_ += size;
  } else {
    // Served from the read-ahead buffer where it holds the bytes; a large array is read straight into `out`.
    auto pread_all = [&](char* to, std::size_t n, std::uint64_t from) {
      while (n > 0) {
        const ssize_t got = ::pread(fd_, to, n, static_cast<off_t>(from));
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) fail(std::string("it cannot be read: ") + std::strerror(errno));
        if (got == 0) fail("it ends early (the file shrank while it was read)");
        to += got, n -= static_cast<std::size_t>(got), from += static_cast<std::uint64_t>(got);
      }
    };
    std::size_t left = size;
    char* to = dst;
    while (left > 0) {
      const std::uint64_t buffered_end = buffered_from_ + buffer_.size();
      if (position_ >= buffered_from_ && position_ < buffered_end) {
        const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(left, buffered_end - position_));
        std::memcpy(to, buffer_.data() + (position_ - buffered_from_), k);
        to += k, left -= k, position_ += k;
      } else if (left >= kGather) {
        pread_all(to, left, position_);
        position_ += left, left = 0;
      } else {
        buffer_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(kGather, end_ - position_)));
        pread_all(buffer_.data(), buffer_.size(), position_);
        buffered_from_ = position_;
      }
    }
  }
  checksum_.update(std::string_view(dst, size));
}

void ByteReader::fail(const std::string& what) const {
  throw Error(context_, "damaged saved reference model: " + what + " (at byte " + std::to_string(position_) + ")");
}

}  // namespace recal::detail
