#pragma once
// Point cloud files: PCD (PCL's format, versions .5 - 0.7; ascii, binary, binary_compressed) and PLY (ascii,
// binary little and big endian). See docs/FORMATS.md.
//
// Fields recal maps onto PointCloud: x y z; normal_x normal_y normal_z (PLY: nx ny nz); rgb / rgba packed into
// 32 bits as 0xAARRGGBB, stored either as U 4 or as the bits of an F 4 (PLY: red green blue); intensity
// (PLY: intensity or scalar_intensity). Other fields (curvature, labels, padding, PLY faces) are read past and
// listed in PointCloudFileInfo::fields. Positions are metres by recal's convention; files carry no unit.
//
// An organized PCD (HEIGHT > 1) becomes an organized PointCloud: a point with a non-finite coordinate is invalid.
// In an unorganized file such points are dropped (and counted in PointCloudFileInfo::dropped_non_finite).
//
// Readers validate the header against itself and against the data (FIELDS/SIZE/TYPE/COUNT agree, WIDTH x HEIGHT ==
// POINTS, the data holds exactly the points the header promises) and throw recal::Error naming the file and the
// problem. What recal writes reads back exactly (bit for bit, for every encoding). All functions are thread-safe.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "recal/core/point_cloud.hpp"

namespace recal {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
enum class PlyEncoding { kAscii, kBinaryLittleEndian };

/// What a point cloud file declared, for reports (`recal info`).
struct PointCloudFileInfo {
  std::string format;               ///< "pcd" or "ply"
  std::string encoding;             ///< "ascii", "binary", "binary_compressed", "binary_little_endian", ...
  std::vector<std::string> fields;  ///< every field / vertex property, in file order
  std::size_t width = 0;            ///< PCD WIDTH; PLY vertex count
  std::size_t height = 1;           ///< PCD HEIGHT; 1 for PLY
  std::size_t points_in_file = 0;   ///< points (vertices) the file holds
  std::size_t dropped_non_finite = 0;  ///< points of an unorganized file dropped for a NaN or infinite coordinate
  /// PCD VIEWPOINT: the sensor's pose in the cloud's frame (origin tx ty tz [m], orientation qw qx qy qz) when the
  /// header has the line; PLY has none. PCL writes 0 0 0 1 0 0 0 whether or not the sensor was there.
  std::optional<Eigen::Isometry3d> viewpoint;
};

/// Reads .pcd or .ply by extension (case-insensitive).
PointCloud read_point_cloud(const std::filesystem::path& file, PointCloudFileInfo* info = nullptr);
/// Writes .pcd or .ply by extension, replacing the file atomically.
void write_point_cloud(const std::filesystem::path& file, const PointCloud& cloud,
                       PcdEncoding pcd_encoding = PcdEncoding::kBinary,
                       PlyEncoding ply_encoding = PlyEncoding::kBinaryLittleEndian);

PointCloud read_pcd(const std::filesystem::path& file, PointCloudFileInfo* info = nullptr);
void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding encoding = PcdEncoding::kBinary);
PointCloud read_ply(const std::filesystem::path& file, PointCloudFileInfo* info = nullptr);
/// PLY has no pixel grid: an organized cloud is written as its valid points.
void write_ply(const std::filesystem::path& file, const PointCloud& cloud,
               PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

/// The same codecs on bytes in memory; `context` names the source in errors.
PointCloud parse_pcd(std::string_view bytes, const std::string& context, PointCloudFileInfo* info = nullptr);
std::string format_pcd(const PointCloud& cloud, PcdEncoding encoding);
PointCloud parse_ply(std::string_view bytes, const std::string& context, PointCloudFileInfo* info = nullptr);
std::string format_ply(const PointCloud& cloud, PlyEncoding encoding);

std::string to_string(PcdEncoding encoding);
std::string to_string(PlyEncoding encoding);

}  // namespace recal
