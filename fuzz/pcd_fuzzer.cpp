// PCD reader: any bytes in a .pcd file; what it accepts must survive a write and a read in every encoding.
#include "clouds.hpp"
#include "fuzz_target.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace {

using namespace recal;

void write_seeds(const std::filesystem::path& dir) {
  const PcdEncoding encodings[] = {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed};
  for (PcdEncoding e : encodings) {
    const std::string name = to_string(e);
    fuzz::write_seed(dir, "full_" + name + ".pcd", format_pcd(fuzz::seed_cloud(6, true), e));
    fuzz::write_seed(dir, "xyz_" + name + ".pcd", format_pcd(fuzz::seed_cloud(5, false), e));
    fuzz::write_seed(dir, "organized_" + name + ".pcd", format_pcd(fuzz::seed_organized_cloud(), e));
  }
  // Headers other writers produce: an older version without HEIGHT, COUNT > 1, padding fields, integer types.
  fuzz::write_seed(dir, "v05_counts.pcd",
                   "# .PCD v.5 - Point Cloud Data file format\nVERSION .5\nFIELDS x y z _ hist\nSIZE 4 4 4 1 2\n"
                   "TYPE F F F U I\nCOUNT 1 1 1 4 3\nWIDTH 2\nPOINTS 2\nDATA ascii\n"
                   "1 2 3 0 0 0 0 -1 2 3\n0.5 nan 1e3 1 2 3 4 7 8 9\n");
  fuzz::write_seed(dir, "rgba_uint.pcd",
                   "VERSION 0.7\nFIELDS x y z rgba intensity\nSIZE 8 8 8 4 2\nTYPE F F F U U\nCOUNT 1 1 1 1 1\n"
                   "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
                   "1 2 3 4278190335 7\n-1 -2 -3 16711680 65535\n");
}

void fuzz_one(std::string_view input) {
  const auto file = fuzz::write_scratch_file("input.pcd", input);
  PointCloudFileInfo info;
  const PointCloud cloud = read_pcd(file, &info);
  fuzz::check(info.points_in_file >= cloud.size(), "a PCD cloud has more points than the file");
  // The encoding of the round trip comes from the input, so that every encoding sees every accepted cloud.
  const auto encoding = static_cast<PcdEncoding>(input.size() % 3);
  const PointCloud back = parse_pcd(format_pcd(cloud, encoding), "round trip");
  fuzz::check(fuzz::same_cloud(cloud, back), "a PCD cloud read back differs from the cloud written");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
