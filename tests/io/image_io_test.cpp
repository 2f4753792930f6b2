#include <gtest/gtest.h>


#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using testing::error_of;

Image<std::uint16_t> ramp(int w, int h) {
  Image<std::uint16_t> image(w, h);
  for (std::size_t i = 0; i < image.size(); ++i) image.pixels[i] = static_cast<std::uint16_t>(i * 37 % 65536);
  image.pixels[0] = 65535;
  image.pixels[1] = 0;
  return image;
}

TEST(ImageIo, SixteenBitRoundTripKeepsEveryValue) {
  testing::TempDir dir;
  const Image<std::uint16_t> image = ramp(61, 17);
  write_png16(dir / "d.png", image);
  const Image<std::uint16_t> back = read_png16(dir / "d.png");
  EXPECT_EQ(back.width, 61);
  EXPECT_EQ(back.height, 17);
  EXPECT_EQ(back.pixels, image.pixels);
  const PngHeader header = inspect_png(dir / "d.png");
  EXPECT_EQ(header.bit_depth, 16);
  EXPECT_EQ(header.channels(), 1);
}

TEST(ImageIo, ColourAndGreyRoundTrip) {
  testing::TempDir dir;
  ColorImage colour(5, 3);
  for (std::size_t i = 0; i < colour.size(); ++i) {
    colour.pixels[i] = {static_cast<std::uint8_t>(i * 10), static_cast<std::uint8_t>(200 - i),
                        static_cast<std::uint8_t>(i * 3)};
  }
  write_color_png(dir / "c.png", colour);
  EXPECT_EQ(read_color_image(dir / "c.png").pixels, colour.pixels);  // RGB order survives OpenCV's BGR
  GrayImage grey(4, 4, 255);
  grey.at(1, 2) = 7;
  write_gray_png(dir / "g.png", grey);
  EXPECT_EQ(read_gray_png(dir / "g.png").pixels, grey.pixels);
  // A grey PNG read as colour is replicated.
  EXPECT_EQ(read_color_image(dir / "g.png").at(1, 2), (Rgb8{7, 7, 7}));
}

TEST(ImageIo, RealDatasetDepthIsSixteenBit) {
  RECAL_SHARED_DATA_OR_SKIP(pair, "tum_fr1_xyz_dvo_pairs/case_1");
  const Image<std::uint16_t> depth = read_png16(pair / "dep_prev.png", "depth");
  EXPECT_EQ(depth.width, 640);
  EXPECT_EQ(depth.height, 480);
  std::size_t valid = 0;
  for (std::uint16_t d : depth.pixels) valid += d != 0;
  EXPECT_EQ(valid, 232510u);  // SOURCE.md
  const std::string message = error_of([&] { read_png16(pair / "img_prev.png", "depth"); });
  EXPECT_NE(message.find("expected a 16-bit single-channel PNG for depth, got 8-bit RGB"), std::string::npos)
      << message;
}

TEST(ImageIoBadInput, EveryDamageIsNamed) {
  testing::TempDir dir;
  write_png16(dir / "good.png", ramp(40, 30));
  const std::string good = testing::read_file(dir / "good.png");
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  GrayImage eight(40, 30, 9);
  write_gray_png(dir / "eight.png", eight);
  const std::pair<std::string, const char*> cases[] = {
      {"", "empty file"},
      {"not a png at all", "bad signature"},
      {good.substr(0, 20), "truncated PNG"},
      {good.substr(0, good.size() / 2), "truncated PNG"},
      {good.substr(0, good.size() - 12), "no IEND chunk"},
      {flipped, "CRC mismatch"},
      {testing::read_file(dir / "eight.png"), "got 8-bit grey (an 8-bit image cannot hold raw depth or IR values)"},
  };
  for (const auto& [bytes, expected] : cases) {
    testing::write_file(dir / "bad.png", bytes);
    const std::string message = error_of([&] { read_png16(dir / "bad.png", "depth"); });
    EXPECT_EQ(message.rfind("[recal] " + (dir / "bad.png").string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  EXPECT_NE(error_of([&] { read_png16(dir / "absent.png"); }).find("does not exist"), std::string::npos);
  EXPECT_NE(error_of([&] { read_png16(dir.path()); }).find("is a directory"), std::string::npos);
  // A 16-bit image where 8-bit colour is expected.
  EXPECT_NE(error_of([&] { read_color_image(dir / "good.png"); }).find("expected an 8-bit colour image"),
            std::string::npos);
  testing::write_file(dir / "cut.jpg", "\xff\xd8\xff\xe0 truncated jpeg");
  EXPECT_NE(error_of([&] { read_color_image(dir / "cut.jpg"); }).find("truncated JPEG"), std::string::npos);
}

// What a reader of a growing recording finds of a PNG its writer has not finished is told from damage: every
// prefix of a valid file is unfinished, the whole file is not, and a file damaged otherwise is left to the reader.
TEST(ImageIo, EveryPrefixOfAnImageIsUnfinishedAndTheWholeFileIsNot) {
  testing::TempDir dir;
  write_png16(dir / "good.png", ramp(40, 30));
  const std::string good = testing::read_file(dir / "good.png");
  for (std::size_t size = 0; size < good.size(); ++size) {
    testing::write_file(dir / "cut.png", good.substr(0, size));
    const std::optional<std::string> why = unfinished_image(dir / "cut.png");
    ASSERT_TRUE(why) << size << " of " << good.size() << " bytes";
    EXPECT_TRUE(why->rfind("truncated PNG", 0) == 0 || why->rfind("empty file", 0) == 0) << *why;
  }
  EXPECT_FALSE(unfinished_image(dir / "good.png"));
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x5a);
  for (const std::string& damaged : {flipped, std::string("not a png at all")}) {
    testing::write_file(dir / "bad.png", damaged);
    EXPECT_FALSE(unfinished_image(dir / "bad.png"));
  }
  testing::write_file(dir / "cut.jpg", "\xff\xd8\xff\xe0 a JPEG without its end");
  EXPECT_EQ(unfinished_image(dir / "cut.jpg").value_or(""), "truncated JPEG (no end-of-image marker)");
}

TEST(ImageIoBadInput, EncodingAnEmptyImageIsAUsageError) {
  EXPECT_THROW(encode_png16(Image<std::uint16_t>()), Error);
  Image<std::uint16_t> lying(4, 4);
  lying.pixels.resize(3);
  EXPECT_THROW(encode_png16(lying), Error);
}

}  // namespace
}  // namespace recal
