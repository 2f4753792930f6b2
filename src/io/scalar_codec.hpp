#pragma once
// Binary and text scalars shared by the PCD and PLY codecs (internal to recal_io). Byte order is explicit, so the
// codecs do not depend on the host's.

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace recal::io_detail {

enum class Scalar { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

inline std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUint8: return 1;
    case Scalar::kInt16:
    case Scalar::kUint16: return 2;
    case Scalar::kInt32:
    case Scalar::kUint32:
    case Scalar::kFloat32: return 4;
    case Scalar::kFloat64: return 8;
  }
  return 0;
}

inline bool scalar_is_float(Scalar s) { return s == Scalar::kFloat32 || s == Scalar::kFloat64; }

/// The raw bits of a scalar of `size` bytes (1, 2, 4 or 8) at `p`.
inline std::uint64_t load_bits(const unsigned char* p, std::size_t size, bool big_endian) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint64_t byte = p[big_endian ? i : size - 1 - i];
    v = (v << 8) | byte;
  }
  return v;
}

inline void store_bits(unsigned char* p, std::uint64_t v, std::size_t size) {  // little endian
  for (std::size_t i = 0; i < size; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

/// The value of a binary scalar.
inline double load_scalar(const unsigned char* p, Scalar s, bool big_endian) {
  const std::uint64_t bits = load_bits(p, scalar_size(s), big_endian);
  switch (s) {
    case Scalar::kInt8: return static_cast<std::int8_t>(bits);
    case Scalar::kUint8: return static_cast<double>(bits);
    case Scalar::kInt16: return static_cast<std::int16_t>(bits);
    case Scalar::kUint16: return static_cast<double>(bits);
    case Scalar::kInt32: return static_cast<std::int32_t>(bits);
    case Scalar::kUint32: return static_cast<double>(bits);
    case Scalar::kFloat32: {
      const auto b = static_cast<std::uint32_t>(bits);
      float f;
      std::memcpy(&f, &b, 4);
      return f;
    }
    case Scalar::kFloat64: {
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
  }
  return 0;
}

inline std::uint32_t float_bits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

inline float bits_float(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}

/// Parses a whole token as a number of type `s`: floats accept nan and inf; integers must be in range.
/// Returns false when the token is not such a number.
inline bool parse_scalar(std::string_view token, Scalar s, double& value) {
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+', writers do not
  if (scalar_is_float(s)) {
    std::from_chars_result r{};
    if (s == Scalar::kFloat32) {
      float f = 0;
      r = std::from_chars(begin, end, f);
      value = f;
    } else {
      r = std::from_chars(begin, end, value);
    }
    return r.ec == std::errc() && r.ptr == end;
  }
  long long v = 0;
  const auto r = std::from_chars(begin, end, v);
  if (r.ec != std::errc() || r.ptr != end) return false;
  long long lo = 0, hi = 0;
  switch (s) {
    case Scalar::kInt8: lo = -128, hi = 127; break;
    case Scalar::kUint8: lo = 0, hi = 255; break;
    case Scalar::kInt16: lo = -32768, hi = 32767; break;
    case Scalar::kUint16: lo = 0, hi = 65535; break;
    case Scalar::kInt32: lo = -2147483648ll, hi = 2147483647ll; break;
    case Scalar::kUint32: lo = 0, hi = 4294967295ll; break;
    default: return false;
  }
  if (v < lo || v > hi) return false;
  value = static_cast<double>(v);
  return true;
}

/// Shortest text that reads back as exactly `f` (or "nan").
inline void append_float(std::string& out, float f) {
  if (f != f) {
    out += "nan";
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, f);
  out.append(buffer, r.ptr);
}

inline void append_integer(std::string& out, long long v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, r.ptr);
}

/// Splits `line` at spaces and tabs into `tokens` (views into `line`).
template <typename Container>
void split_tokens(std::string_view line, Container& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

}  // namespace recal::io_detail
