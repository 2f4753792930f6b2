#include "recal/core/point_cloud.hpp"

#include <limits>

#include "recal/core/error.hpp"

namespace recal {

std::size_t PointCloud::count_valid() const {
  if (valid.empty()) return points.size();
  std::size_t n = 0;
  for (std::uint8_t v : valid) n += v != 0;
  return n;
}

void PointCloud::check_consistent(const std::string& context) const {
  const std::size_t n = points.size();
  auto check = [&](std::size_t attribute_size, const char* name) {
    if (attribute_size != 0 && attribute_size != n) {
      throw Error(context, std::string(name) + " has " + std::to_string(attribute_size) + " entries for " +
                               std::to_string(n) + " points");
    }
  };
  check(normals.size(), "normals");
  check(covariances.size(), "covariances");
  check(intensities.size(), "intensities");
  check(colors.size(), "colors");
  check(valid.size(), "validity mask");
  if (width * height != n) {
    throw Error(context, "width x height (" + std::to_string(width) + " x " + std::to_string(height) +
                             ") does not match the point count " + std::to_string(n));
  }
  if (organized() && valid.size() != n) throw Error(context, "organized cloud without a validity mask");
}

PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  PointCloud out;
  out.points.reserve(indices.size());
  for (std::size_t i : indices) out.points.push_back(cloud.points[i]);
  auto copy_attribute = [&](const auto& from, auto& to) {
    if (from.empty()) return;
    to.reserve(indices.size());
    for (std::size_t i : indices) to.push_back(from[i]);
  };
  copy_attribute(cloud.normals, out.normals);
  copy_attribute(cloud.covariances, out.covariances);
  copy_attribute(cloud.intensities, out.intensities);
  copy_attribute(cloud.colors, out.colors);
  out.width = out.points.size();
  out.height = 1;
  return out;
}

PointCloud drop_invalid(const PointCloud& cloud) {
  if (cloud.valid.empty()) {
    PointCloud out = cloud;
    out.width = out.points.size();
    out.height = 1;
    return out;
  }
  std::vector<std::size_t> indices;
  indices.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.valid[i]) indices.push_back(i);
  }
  return select(cloud, indices);
}

void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (auto& p : cloud.points) p = R * p + t;  // NaN stays NaN for invalid pixels
  for (auto& n : cloud.normals) n = R * n;
  for (auto& C : cloud.covariances) C = R * C * R.transpose();
}

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T) {
  PointCloud out = cloud;
  transform_in_place(out, T);
  return out;
}

}  // namespace recal
