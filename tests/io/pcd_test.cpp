#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <set>

#include "cloud_fixtures.hpp"
#include "recal/core/error.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using testing::clouds_identical;

using testing::error_of;

const PcdEncoding kEncodings[] = {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed};

TEST(Pcd, EveryEncodingRoundTripsEveryAttributeExactly) {
  const PointCloud cloud = testing::full_cloud(2000, 7);
  for (PcdEncoding e : kEncodings) {
    SCOPED_TRACE(to_string(e));
    PointCloudFileInfo info;
    const PointCloud back = parse_pcd(format_pcd(cloud, e), "memory", &info);
    EXPECT_TRUE(clouds_identical(cloud, back));
    EXPECT_EQ(info.encoding, to_string(e));
    EXPECT_EQ(info.fields, (std::vector<std::string>{"x", "y", "z", "normal_x", "normal_y", "normal_z", "rgb",
                                                     "intensity"}));
  }
}

TEST(Pcd, OrganizedCloudsKeepTheirGridAndValidity) {
  const PointCloud cloud = testing::organized_cloud();
  for (PcdEncoding e : kEncodings) {
    SCOPED_TRACE(to_string(e));
    PointCloudFileInfo info;
    const PointCloud back = parse_pcd(format_pcd(cloud, e), "memory", &info);
    EXPECT_TRUE(clouds_identical(cloud, back));
    EXPECT_TRUE(back.organized());
    EXPECT_EQ(back.count_valid(), 8u);
    EXPECT_EQ(info.width, 4u);
    EXPECT_EQ(info.height, 3u);
  }
}

TEST(Pcd, PositionsOnlyAndEmptyCloudsRoundTrip) {
  PointCloud xyz;
  xyz.push_back({1, 2, 3});
  xyz.push_back({-4, 5e-7f, 6e6f});
  PointCloud empty;
  for (PcdEncoding e : kEncodings) {
    EXPECT_TRUE(clouds_identical(xyz, parse_pcd(format_pcd(xyz, e), "memory")));
    EXPECT_TRUE(clouds_identical(empty, parse_pcd(format_pcd(empty, e), "memory")));
  }
}

TEST(Pcd, WritesThroughTheFileApiAndPicksTheFormatByExtension) {
  testing::TempDir dir;
  const PointCloud cloud = testing::full_cloud(50, 3);
  write_point_cloud(dir / "a.PCD", cloud, PcdEncoding::kBinaryCompressed);
  PointCloudFileInfo info;
  EXPECT_TRUE(clouds_identical(cloud, read_point_cloud(dir / "a.PCD", &info)));
  EXPECT_EQ(info.format, "pcd");
  EXPECT_EQ(info.encoding, "binary_compressed");
  EXPECT_THROW(write_point_cloud(dir / "a.xyz", cloud), Error);
  EXPECT_THROW(read_point_cloud(dir / "a.xyz"), Error);
}

TEST(Pcd, UnorganizedNonFinitePointsAreDroppedAndCounted) {
  const std::string text =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n"
      "1 2 3\nnan nan nan\n4 5 6\n";
  PointCloudFileInfo info;
  const PointCloud c = parse_pcd(text, "memory", &info);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1].x(), 4.0f);
  EXPECT_EQ(info.points_in_file, 3u);
  EXPECT_EQ(info.dropped_non_finite, 1u);
}

TEST(Pcd, ReadsOtherTypesCountsAndPaddingFields) {
  // Doubles, an unsigned 8-bit label, a 3-value descriptor and PCL's "_" padding, in binary.
  std::string text =
      "VERSION 0.7\nFIELDS x y z label _ desc\nSIZE 8 8 8 1 1 4\nTYPE F F F U U F\nCOUNT 1 1 1 1 3 3\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    const double xyz[3] = {1.25 + i, -2.5, 0.125};
    text.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    text.append(4, '\x07');                 // label + padding
    text.append(12, '\0');                  // descriptor
  }
  PointCloudFileInfo info;
  const PointCloud c = parse_pcd(text, "memory", &info);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(2.25f, -2.5f, 0.125f));
  EXPECT_FALSE(c.has_intensities());
  EXPECT_EQ(info.fields.size(), 6u);
}

TEST(Pcd, ReportsTheViewpointTheHeaderDeclares) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n";
  const std::string tail = "POINTS 1\nDATA ascii\n1 2 3\n";
  PointCloudFileInfo info;
  parse_pcd(head + "VIEWPOINT 0.5 -1 2 0 0 0 1\n" + tail, "memory", &info);  // 180 degrees about z
  ASSERT_TRUE(info.viewpoint.has_value());
  EXPECT_TRUE(info.viewpoint->translation().isApprox(Eigen::Vector3d(0.5, -1, 2)));
  EXPECT_TRUE(info.viewpoint->linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  parse_pcd(head + "VIEWPOINT 0 0 0 1 0 0 0\n" + tail, "memory", &info);  // PCL's default
  ASSERT_TRUE(info.viewpoint.has_value());
  EXPECT_TRUE(info.viewpoint->matrix().isIdentity());
  parse_pcd(head + tail, "memory", &info);
  EXPECT_FALSE(info.viewpoint.has_value());
}

TEST(Pcd, ReadsPackedColourWrittenAsAFloatText) {
  // 0x00ff8000 as a float is a denormal; a writer that prints the float gets this text.
  float f;
  const std::uint32_t bits = 0x00ff8000u;
  std::memcpy(&f, &bits, 4);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", static_cast<double>(f));
  const std::string text =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
      "0 0 1 " + std::string(buffer) + "\n0 0 2 4278255360\n";
  const PointCloud c = parse_pcd(text, "memory");
  EXPECT_EQ(c.colors[0], (Rgb8{255, 128, 0}));
  EXPECT_EQ(c.colors[1], (Rgb8{0, 255, 0}));
}

// ---- the PCL test clouds ---------------------------------------------------------------------------------------

struct PclCloud {
  const char* name;
  std::size_t points;
  const char* encoding;
  bool normals, colors, intensities;
};

TEST(PclData, EveryCloudReadsWithTheRightCountAndAttributes) {
  RECAL_SHARED_DATA_OR_SKIP(root, "pcl_bunny");
  const PclCloud clouds[] = {
      {"bunny.pcd", 397, "ascii", false, false, false},   {"bun0.pcd", 397, "ascii", true, false, false},
      {"bun4.pcd", 361, "ascii", false, false, false},    {"bun01.pcd", 200, "ascii", false, false, false},
      {"bun02.pcd", 217, "ascii", false, false, false},   {"bun03.pcd", 197, "ascii", false, false, false},
      {"milk_color.pcd", 13704, "binary_compressed", false, true, false},
      {"office1_keypoints.pcd", 1318, "binary", false, false, true},
      {"office2_keypoints.pcd", 1123, "binary", false, false, true},
  };
  for (const PclCloud& expected : clouds) {
    SCOPED_TRACE(expected.name);
    PointCloudFileInfo info;
    const PointCloud c = read_point_cloud(root / expected.name, &info);
    EXPECT_EQ(c.size(), expected.points);
    EXPECT_EQ(info.points_in_file, expected.points);
    EXPECT_EQ(info.encoding, expected.encoding);
    EXPECT_EQ(c.has_normals(), expected.normals);
    EXPECT_EQ(c.has_colors(), expected.colors);
    EXPECT_EQ(c.has_intensities(), expected.intensities);
    EXPECT_FALSE(c.organized());
    for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
  }
}

TEST(PclData, AsciiValuesMatchTheText) {
  RECAL_SHARED_DATA_OR_SKIP(root, "pcl_bunny");
  const PointCloud bunny = read_pcd(root / "bunny.pcd");
  EXPECT_EQ(bunny.points[0], Eigen::Vector3f(0.0054216f, 0.11349f, 0.040749f));
  EXPECT_EQ(bunny.points[1], Eigen::Vector3f(-0.0017447f, 0.11425f, 0.041273f));
  const PointCloud bun0 = read_pcd(root / "bun0.pcd");
  EXPECT_EQ(bun0.points[0], Eigen::Vector3f(0.0054215998f, 0.11349f, 0.040748999f));
  EXPECT_EQ(bun0.normals[0], Eigen::Vector3f(-0.16884723f, -0.45159745f, -0.87609947f));
  // The same scan at different precision (SOURCE.md: identical within 1e-8).
  ASSERT_EQ(bunny.size(), bun0.size());
  for (std::size_t i = 0; i < bunny.size(); ++i) ASSERT_LT((bunny.points[i] - bun0.points[i]).norm(), 1e-6f);
  EXPECT_EQ(bunny.points.back(), Eigen::Vector3f(-0.07793f, 0.17516f, -0.0444f));
  EXPECT_EQ(read_pcd(root / "bun4.pcd").points.back(), Eigen::Vector3f(-0.046917f, 0.080411f, 0.022365f));
}

TEST(PclData, BinaryValuesMatchTheRawBytes) {
  RECAL_SHARED_DATA_OR_SKIP(root, "pcl_bunny");
  const std::string bytes = testing::read_file(root / "office1_keypoints.pcd");
  const std::size_t data = bytes.find("DATA binary\n") + std::strlen("DATA binary\n");
  const PointCloud c = read_pcd(root / "office1_keypoints.pcd");
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{1317}}) {
    float raw[4];
    std::memcpy(raw, bytes.data() + data + 16 * i, 16);
    EXPECT_EQ(c.points[i], Eigen::Vector3f(raw[0], raw[1], raw[2]));
    EXPECT_EQ(c.intensities[i], raw[3]);
  }
}

TEST(PclData, CompressedColourCloudIsPlausibleAndSurvivesEveryEncoding) {
  RECAL_SHARED_DATA_OR_SKIP(root, "pcl_bunny");
  const PointCloud milk = read_pcd(root / "milk_color.pcd");
  // A milk carton on a table, a few tens of centimetres across, in many colours.
  Eigen::Vector3f lo = milk.points[0], hi = milk.points[0];
  for (const auto& p : milk.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_LT((hi - lo).maxCoeff(), 3.0f);
  EXPECT_GT((hi - lo).maxCoeff(), 0.05f);
  std::set<std::array<std::uint8_t, 3>> distinct(milk.colors.begin(), milk.colors.end());
  EXPECT_GT(distinct.size(), 100u);
  for (PcdEncoding e : kEncodings) EXPECT_TRUE(clouds_identical(milk, parse_pcd(format_pcd(milk, e), "memory")));
}

// ---- bad input -------------------------------------------------------------------------------------------------

const std::string kHeader = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                            "POINTS 2\nDATA ";

TEST(PcdBadInput, HeaderInconsistenciesNameTheProblem) {
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {"", "empty file"},
      {"garbage\x01\x02 that is not a header\n", "not a PCD file"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "SIZE has 2 values but FIELDS names 3"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "TYPE has 2 values"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "COUNT has 2 values"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n1 2 3\n",
       "POINTS 3 != WIDTH x HEIGHT"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "TYPE F SIZE 2"},
      {"VERSION 0.7\nFIELDS x y q\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "no x y z fields"},
      {kHeader + "lzma\n", "unknown DATA encoding"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n", "no DATA line"},
      {"VERSION 0.7\nFIELDS x y z\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "FIELDS appears twice"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\nHEIGHT 1\nDATA ascii\n",
       "WIDTH value \"-1\""},
  };
  for (const Case& c : cases) {
    const std::string message = error_of([&] { parse_pcd(c.text, "bad.pcd"); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << "got: " << message << "\nfor: " << c.text;
    EXPECT_EQ(message.rfind("[recal] bad.pcd: ", 0), 0u) << message;
  }
}

TEST(PcdBadInput, DataThatDisagreesWithTheHeader) {
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {kHeader + "ascii\n1 2 3\n", "has 1 points, the header declares 2"},
      {kHeader + "ascii\n1 2 3\n4 5 6\n7 8 9\n", "more than the 2 points"},
      {kHeader + "ascii\n1 2 3\n4 5\n", "line 2 has 2 values, the header declares 3"},
      {kHeader + "ascii\n1 2 3\n4 five 6\n", "\"five\" is not a valid F4 value for field y"},
      {kHeader + "binary\n" + std::string(20, '\0'), "binary data is 20 bytes, the header declares 2 points of 12"},
      {kHeader + "binary\n" + std::string(30, '\0'), "binary data is 30 bytes"},
      {kHeader + "binary_compressed\n\x05", "no size words"},
      {kHeader + "binary_compressed\n" + std::string("\x04\0\0\0\x10\0\0\0", 8) + "abcd",
       "decompresses to 16 bytes, the header declares 2 points of 12 bytes = 24"},
      {kHeader + "binary_compressed\n" + std::string("\x40\0\0\0\x18\0\0\0", 8) + "abcd", "truncated"},
      {kHeader + "binary_compressed\n" + std::string("\x02\0\0\0\x18\0\0\0", 8) + "\x20\x05", "corrupt LZF"},
  };
  for (const Case& c : cases) {
    const std::string message = error_of([&] { parse_pcd(c.text, "bad.pcd"); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << "got: " << message;
  }
}

TEST(PcdBadInput, TruncatedFilesOfEveryEncodingAreErrors) {
  testing::TempDir dir;
  const PointCloud cloud = testing::full_cloud(300, 11);
  for (PcdEncoding e : kEncodings) {
    SCOPED_TRACE(to_string(e));
    const std::string full = format_pcd(cloud, e);
    for (double fraction : {0.05, 0.5, 0.9, 0.999}) {
      const std::string cut = full.substr(0, static_cast<std::size_t>(static_cast<double>(full.size()) * fraction));
      testing::write_file(dir / "cut.pcd", cut);
      const std::string message = error_of([&] { read_pcd(dir / "cut.pcd"); });
      EXPECT_NE(message.find("cut.pcd"), std::string::npos) << "fraction " << fraction << ": " << message;
    }
  }
  EXPECT_NE(error_of([&] { read_pcd(dir / "missing.pcd"); }).find("does not exist"), std::string::npos);
}

}  // namespace
}  // namespace recal
