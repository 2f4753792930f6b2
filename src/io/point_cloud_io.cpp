#include "recal/io/point_cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <limits>

#include "cloud_finish.hpp"
#include "file_bytes.hpp"
#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"

namespace recal {
namespace io_detail {

std::size_t finish_decoded_cloud(PointCloud& cloud) {
  const std::size_t n = cloud.points.size();
  auto finite = [](const Eigen::Vector3f& p) { return p.allFinite(); };
  if (cloud.height > 1) {
    cloud.valid.assign(n, 1);
    const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(cloud.points[i])) {
        cloud.valid[i] = 0;
        cloud.points[i] = nan;
      }
    }
    return 0;
  }
  if (std::all_of(cloud.points.begin(), cloud.points.end(), finite)) return 0;
  std::vector<std::size_t> keep;
  keep.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (finite(cloud.points[i])) keep.push_back(i);
  }
  cloud = select(cloud, keep);
  return n - keep.size();
}

PointCloud writable_cloud(const PointCloud& cloud, const char* context) {
  cloud.check_consistent(context);
  if (!cloud.organized() && !cloud.valid.empty()) return drop_invalid(cloud);
  return cloud;
}

}  // namespace io_detail

namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

PointCloud read_pcd(const std::filesystem::path& file, PointCloudFileInfo* info) {
  return parse_pcd(io_detail::read_file_bytes(file), file.string(), info);
}

PointCloud read_ply(const std::filesystem::path& file, PointCloudFileInfo* info) {
  return parse_ply(io_detail::read_file_bytes(file), file.string(), info);
}

void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  write_file_atomically(file, format_pcd(cloud, encoding), false);
}

void write_ply(const std::filesystem::path& file, const PointCloud& cloud, PlyEncoding encoding) {
  write_file_atomically(file, format_ply(cloud, encoding), false);
}

PointCloud read_point_cloud(const std::filesystem::path& file, PointCloudFileInfo* info) {
  const std::string ext = lower_extension(file);
  if (ext == ".pcd") return read_pcd(file, info);
  if (ext == ".ply") return read_ply(file, info);
  throw Error(file.string(), "unknown point cloud extension \"" + ext + "\" (recal reads .pcd and .ply)");
}

void write_point_cloud(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding pcd_encoding,
                       PlyEncoding ply_encoding) {
  const std::string ext = lower_extension(file);
  if (ext == ".pcd") return write_pcd(file, cloud, pcd_encoding);
  if (ext == ".ply") return write_ply(file, cloud, ply_encoding);
  throw Error(file.string(), "unknown point cloud extension \"" + ext + "\" (recal writes .pcd and .ply)",
              ErrorKind::kUsage);
}

std::string to_string(PcdEncoding encoding) {
  switch (encoding) {
    case PcdEncoding::kAscii: return "ascii";
    case PcdEncoding::kBinary: return "binary";
    case PcdEncoding::kBinaryCompressed: return "binary_compressed";
  }
  return "?";
}

std::string to_string(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::kAscii: return "ascii";
    case PlyEncoding::kBinaryLittleEndian: return "binary_little_endian";
  }
  return "?";
}

}  // namespace recal
