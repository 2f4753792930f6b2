#include <gtest/gtest.h>

#include <random>
#include <string>

#include "recal/core/error.hpp"
#include "recal/io/lzf.hpp"

namespace recal {
namespace {

std::string random_bytes(std::size_t n, unsigned seed, int alphabet) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, alphabet - 1);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(byte(rng));
  return s;
}

TEST(Lzf, RoundTripsEmptyTinyRepetitiveAndRandomData) {
  const std::string inputs[] = {
      "",
      "a",
      "ab",
      "abc",
      std::string(1000, 'x'),                  // one long run: overlapping references
      std::string(100000, '\0'),               // longer than the longest match and the largest distance
      random_bytes(70000, 1, 256),             // incompressible
      random_bytes(70000, 2, 3),               // small alphabet: many short matches
  };
  for (const std::string& in : inputs) {
    const std::string packed = lzf_compress(in);
    EXPECT_LE(packed.size(), in.size() + in.size() / 32 + 1);
    EXPECT_EQ(lzf_decompress(packed, in.size(), "test"), in);
  }
}

TEST(Lzf, CompressesRepeatedRecords) {
  std::string in;
  for (int i = 0; i < 5000; ++i) in += "0123456789abcdef";
  EXPECT_LT(lzf_compress(in).size(), in.size() / 20);
}

TEST(Lzf, DecodesAHandWrittenStream) {
  // literal "abc" (control 2), then a reference of length 6 (stored 4) at distance 3 (stored 2): "abcabcabc".
  const std::string stream = std::string("\x02" "abc", 4) + std::string("\x80\x02", 2);
  EXPECT_EQ(lzf_decompress(stream, 9, "test"), "abcabcabc");
}

TEST(Lzf, RejectsCorruptStreams) {
  const std::string good = lzf_compress(std::string(500, 'q') + "tail");
  EXPECT_THROW(lzf_decompress(good, 503, "test"), Error);          // wrong expected size
  EXPECT_THROW(lzf_decompress(good, 505, "test"), Error);
  EXPECT_THROW(lzf_decompress(good.substr(0, good.size() - 2), 504, "test"), Error);  // truncated
  EXPECT_THROW(lzf_decompress(std::string("\x20\x05", 2), 10, "test"), Error);       // reference before start
  EXPECT_THROW(lzf_decompress(std::string("\x05" "ab", 3), 6, "test"), Error);       // literal past the end
  EXPECT_THROW(lzf_decompress(std::string("\xe0", 1), 10, "test"), Error);           // missing length byte
  try {
    lzf_decompress(std::string("\x20\x05", 2), 10, "cloud.pcd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cloud.pcd"), std::string::npos);
  }
}

}  // namespace
}  // namespace recal
