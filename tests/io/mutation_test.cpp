// Damaged files must give a recal::Error or a valid result, never a crash, a hang or another exception type.
// Each reader gets a few hundred seeded mutations of a valid file: flipped bytes, cuts and inserted junk.
#include <gtest/gtest.h>

#include <random>

#include "cloud_fixtures.hpp"
#include "recal/core/error.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/lzf.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

std::string mutate(const std::string& in, std::mt19937& rng) {
  std::string s = in;
  std::uniform_int_distribution<int> kind(0, 3);
  std::uniform_int_distribution<std::size_t> at(0, s.empty() ? 0 : s.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  switch (kind(rng)) {
    case 0:  // flip a few bytes
      for (int k = 0; k < 1 + byte(rng) % 4 && !s.empty(); ++k) s[at(rng)] = static_cast<char>(byte(rng));
      break;
    case 1:  // cut
      s.resize(at(rng));
      break;
    case 2:  // insert junk
      s.insert(at(rng), std::string(static_cast<std::size_t>(1 + byte(rng) % 16), static_cast<char>(byte(rng))));
      break;
    default:  // a digit of the header changed, which often makes the counts disagree
      for (std::size_t i = 0; i < std::min<std::size_t>(s.size(), 300); ++i) {
        if (s[i] >= '0' && s[i] <= '9' && byte(rng) < 40) s[i] = static_cast<char>('0' + byte(rng) % 10);
      }
      break;
  }
  return s;
}

template <typename Parse>
void expect_only_recal_errors(const std::string& valid, Parse&& parse, unsigned seed, int rounds = 300) {
  std::mt19937 rng(seed);
  int errors = 0;
  for (int round = 0; round < rounds; ++round) {
    const std::string damaged = mutate(valid, rng);
    try {
      parse(damaged);
    } catch (const Error&) {
      ++errors;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "round " << round << ": not a recal::Error: " << e.what();
    }
  }
  EXPECT_GT(errors, rounds / 10);  // the mutations do damage
}

TEST(Mutation, PcdEveryEncoding) {
  const PointCloud cloud = testing::full_cloud(60, 4);
  unsigned seed = 1;
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    expect_only_recal_errors(format_pcd(cloud, e), [](const std::string& s) { parse_pcd(s, "m.pcd"); }, seed++);
  }
  expect_only_recal_errors(format_pcd(testing::organized_cloud(), PcdEncoding::kBinaryCompressed),
                           [](const std::string& s) { parse_pcd(s, "m.pcd"); }, seed++);
}

TEST(Mutation, PlyBothEncodings) {
  const PointCloud cloud = testing::full_cloud(60, 5);
  expect_only_recal_errors(format_ply(cloud, PlyEncoding::kAscii), [](const std::string& s) { parse_ply(s, "m.ply"); }, 11);
  expect_only_recal_errors(format_ply(cloud, PlyEncoding::kBinaryLittleEndian),
                           [](const std::string& s) { parse_ply(s, "m.ply"); }, 12);
}

TEST(Mutation, LzfStreams) {
  std::string data;
  for (int i = 0; i < 400; ++i) data += "point " + std::to_string(i % 37) + ";";
  const std::string packed = lzf_compress(data);
  expect_only_recal_errors(packed, [&](const std::string& s) { lzf_decompress(s, data.size(), "m"); }, 21);
}

TEST(Mutation, PngAndCalibrationFiles) {
  testing::TempDir dir;
  DepthImage depth(24, 16);
  for (std::size_t i = 0; i < depth.size(); ++i) depth.pixels[i] = static_cast<std::uint16_t>(i * 91);
  expect_only_recal_errors(encode_png16(depth), [&](const std::string& s) {
    testing::write_file(dir / "m.png", s);
    read_png16(dir / "m.png");
  }, 31, 120);
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.workspace_world = AlignedBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 1)};
  expect_only_recal_errors(calibration_to_json(c).dump(2), [&](const std::string& s) {
    testing::write_file(dir / "m.json", s);
    read_calibration(dir / "m.json");
  }, 32, 120);
}

}  // namespace
}  // namespace recal
