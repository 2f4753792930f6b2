#include <gtest/gtest.h>

#include <cstring>

#include "cloud_fixtures.hpp"
#include "recal/core/error.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using testing::clouds_identical;

using testing::error_of;

TEST(Ply, BothEncodingsRoundTripEveryAttributeExactly) {
  const PointCloud cloud = testing::full_cloud(1500, 5);
  for (PlyEncoding e : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
    SCOPED_TRACE(to_string(e));
    PointCloudFileInfo info;
    EXPECT_TRUE(clouds_identical(cloud, parse_ply(format_ply(cloud, e), "memory", &info)));
    EXPECT_EQ(info.format, "ply");
    EXPECT_EQ(info.encoding, to_string(e));
    EXPECT_EQ(info.fields, (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue",
                                                     "intensity"}));
  }
}

TEST(Ply, OrganizedCloudsAreWrittenAsTheirValidPoints) {
  const PointCloud organized = testing::organized_cloud();
  const PointCloud back = parse_ply(format_ply(organized, PlyEncoding::kBinaryLittleEndian), "memory");
  EXPECT_TRUE(clouds_identical(drop_invalid(organized), back));
}

TEST(Ply, FileApiByExtension) {
  testing::TempDir dir;
  const PointCloud cloud = testing::full_cloud(40, 9);
  write_point_cloud(dir / "c.ply", cloud, PcdEncoding::kBinary, PlyEncoding::kAscii);
  EXPECT_EQ(testing::read_file(dir / "c.ply").find("format ascii 1.0"), 4u);
  EXPECT_TRUE(clouds_identical(cloud, read_point_cloud(dir / "c.ply")));
}

TEST(Ply, ReadsFacesListsOtherTypesAndBigEndian) {
  // A mesh written by another tool: doubles, an unknown property, colour with alpha, and a face list.
  const std::string ascii =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info test\r\nelement vertex 3\r\n"
      "property double x\r\nproperty double y\r\nproperty double z\r\nproperty float confidence\r\n"
      "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\nproperty uchar alpha\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0 0.5 255 0 0 255\r\n1 0 0 0.5 0 255 0 255\r\n0 1 0 0.5 0 0 255 255\r\n3 0 1 2\r\n";
  PointCloudFileInfo info;
  const PointCloud c = parse_ply(ascii, "mesh.ply", &info);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(c.colors[2], (Rgb8{0, 0, 255}));
  EXPECT_FALSE(c.has_normals());
  EXPECT_EQ(info.fields.size(), 8u);

  // Faces before vertices, big endian, a float intensity.
  std::string big = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                    "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float scalar_intensity\nend_header\n";
  big += '\x02';
  big += std::string("\0\0\0\0\0\0\0\x01", 8);
  auto put = [&](float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, 4);
    for (int k = 3; k >= 0; --k) big += static_cast<char>((b >> (8 * k)) & 0xff);
  };
  for (float f : {1.5f, -2.0f, 3.25f, 100.0f, 4.0f, 5.0f, 6.0f, 7.0f}) put(f);
  const PointCloud b = parse_ply(big, "big.ply");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.points[0], Eigen::Vector3f(1.5f, -2.0f, 3.25f));
  EXPECT_EQ(b.intensities[1], 7.0f);
}

const std::string kHeader = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                            "property float z\nend_header\n";

TEST(PlyBadInput, NamesTheProblem) {
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {"", "empty file"},
      {"\x89PNG garbage\n", "not a PLY file"},
      {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n", "no end_header"},
      {"ply\nformat ascii 2.0\nend_header\n", "unsupported PLY version"},
      {"ply\nformat utf8 1.0\nend_header\n", "unknown format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n", "unknown property type"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
       "no x y z"},
      {"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no vertex element"},
      {kHeader + "1 2 3\n", "truncated"},
      {kHeader + "1 2 3\n4 5\n", "too few values"},
      {kHeader + "1 2 3\n4 5 6 7\n", "has 4 values, the header declares 3"},
      {kHeader + "1 2 3\n4 x 6\n", "\"x\" is not a valid value for property y"},
      {kHeader + "1 2 3\n4 5 6\n7 8 9\n", "continues after"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n" + std::string(20, '\x01'),
       "truncated"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n" + std::string(20, '\x01'),
       "more than the file can hold"},
  };
  for (const Case& c : cases) {
    const std::string message = error_of([&] { parse_ply(c.text, "bad.ply"); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << "got: " << message << "\nfor: " << c.text;
    EXPECT_EQ(message.rfind("[recal] bad.ply: ", 0), 0u) << message;
  }
}

TEST(PlyBadInput, TruncatedBinaryFilesAreErrors) {
  const std::string full = format_ply(testing::full_cloud(100, 2), PlyEncoding::kBinaryLittleEndian);
  for (std::size_t keep : {std::size_t{10}, full.size() / 2, full.size() - 1}) {
    EXPECT_NE(error_of([&] { parse_ply(full.substr(0, keep), "cut.ply"); }).find("cut.ply"), std::string::npos);
  }
}

}  // namespace
}  // namespace recal
