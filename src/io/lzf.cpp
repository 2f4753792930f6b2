#include "recal/io/lzf.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "recal/core/error.hpp"

namespace recal {
namespace {

constexpr std::size_t kMaxLiteral = 32;        // control bytes 0..31
constexpr std::size_t kMaxDistance = 1 << 13;  // 13 bits of distance, stored minus one
constexpr std::size_t kMaxMatch = 7 + 255 + 2;  // short length 7 + extension byte, stored minus two
constexpr int kHashBits = 14;

std::uint32_t hash3(const unsigned char* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  // Fibonacci hashing of the three bytes; any spread-out hash works, the format does not depend on it.
  return (v * 2654435761u) >> (32 - kHashBits);
}

void flush_literals(std::string& out, const unsigned char* data, std::size_t start, std::size_t end) {
  while (start < end) {
    const std::size_t n = std::min(kMaxLiteral, end - start);
    out.push_back(static_cast<char>(n - 1));
    out.append(reinterpret_cast<const char*>(data + start), n);
    start += n;
  }
}

}  // namespace

std::string lzf_compress(std::string_view input) {
  const auto* data = reinterpret_cast<const unsigned char*>(input.data());
  const std::size_t n = input.size();
  std::string out;
  out.reserve(n / 2 + 16);
  // Last position + 1 of each 3-byte hash (0 = none), so that the table starts empty.
  std::vector<std::size_t> table(std::size_t{1} << kHashBits, 0);
  std::size_t literal_start = 0;
  std::size_t i = 0;
  while (i + 2 < n) {
    const std::uint32_t h = hash3(data + i);
    const std::size_t candidate_plus_one = table[h];
    table[h] = i + 1;
    if (candidate_plus_one != 0) {
      const std::size_t candidate = candidate_plus_one - 1;
      const std::size_t distance = i - candidate;  // >= 1
      if (distance <= kMaxDistance && data[candidate] == data[i] && data[candidate + 1] == data[i + 1] &&
          data[candidate + 2] == data[i + 2]) {
        const std::size_t limit = std::min(kMaxMatch, n - i);
        std::size_t length = 3;
        while (length < limit && data[candidate + length] == data[i + length]) ++length;
        flush_literals(out, data, literal_start, i);
        const std::size_t stored_length = length - 2;
        const std::size_t stored_distance = distance - 1;
        if (stored_length < 7) {
          out.push_back(static_cast<char>((stored_length << 5) | (stored_distance >> 8)));
        } else {
          out.push_back(static_cast<char>((7u << 5) | (stored_distance >> 8)));
          out.push_back(static_cast<char>(stored_length - 7));
        }
        out.push_back(static_cast<char>(stored_distance & 0xffu));
        // Index the last two positions of the match, so that a following match can start there; indexing every
        // position inside it was neither smaller nor faster on point data (bench_io_formats).
        for (std::size_t j = std::max(i + 1, i + length - 2); j < i + length && j + 2 < n; ++j) {
          table[hash3(data + j)] = j + 1;
        }
        i += length;
        literal_start = i;
        continue;
      }
    }
    ++i;
  }
  flush_literals(out, data, literal_start, n);
  return out;
}

std::string lzf_decompress(std::string_view input, std::size_t expected_size, const std::string& context) {
  const auto* in = reinterpret_cast<const unsigned char*>(input.data());
  const std::size_t n = input.size();
  std::string out(expected_size, '\0');
  auto* o = reinterpret_cast<unsigned char*>(out.data());
  std::size_t ip = 0, op = 0;
  auto corrupt = [&](const std::string& what) -> Error {
    return Error(context, "corrupt LZF data (" + what + " at compressed byte " + std::to_string(ip) + ")");
  };
  while (ip < n) {
    const std::size_t control = in[ip++];
    if (control < kMaxLiteral) {
      const std::size_t length = control + 1;
      if (n - ip < length) throw corrupt("literal run past the end of the input");
      if (expected_size - op < length) throw corrupt("output longer than the expected " + std::to_string(expected_size) + " bytes");
      std::copy(in + ip, in + ip + length, o + op);
      ip += length;
      op += length;
    } else {
      std::size_t length = control >> 5;
      if (length == 7) {
        if (ip >= n) throw corrupt("length byte missing");
        length += in[ip++];
      }
      length += 2;
      if (ip >= n) throw corrupt("distance byte missing");
      const std::size_t distance = (((control & 31u) << 8) | in[ip++]) + 1;
      if (distance > op) throw corrupt("back reference before the start of the output");
      if (expected_size - op < length) throw corrupt("output longer than the expected " + std::to_string(expected_size) + " bytes");
      // Byte by byte: a reference may overlap the bytes it produces.
      for (std::size_t k = 0; k < length; ++k, ++op) o[op] = o[op - distance];
    }
  }
  if (op != expected_size) {
    throw Error(context, "corrupt LZF data (decodes to " + std::to_string(op) + " bytes, the header says " +
                             std::to_string(expected_size) + ")");
  }
  return out;
}

}  // namespace recal
