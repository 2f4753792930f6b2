#pragma once
// LZF compression, the byte format of PCD's binary_compressed data (Marc Lehmann's liblzf format).
//
// A stream is a sequence of runs, each opened by a control byte c:
//   c < 32:  a literal run of c + 1 bytes follows;
//   c >= 32: a back reference of length (c >> 5) + 2 bytes, where a length field of 7 continues in one more byte
//            that is added; the distance is ((c & 31) << 8 | next byte) + 1 bytes back from the output position.
// References may overlap their own output (distance smaller than length repeats a pattern).
// Thread-safe: no shared state.

#include <cstddef>
#include <string>
#include <string_view>

namespace recal {

/// Compresses `input`; never fails. Incompressible input grows by at most one byte per 32.
std::string lzf_compress(std::string_view input);

/// Decompresses a stream that must decode to exactly `expected_size` bytes; throws recal::Error naming `context`
/// for a stream that is malformed, references data before its start, or decodes to another size.
std::string lzf_decompress(std::string_view input, std::size_t expected_size, const std::string& context);

}  // namespace recal
