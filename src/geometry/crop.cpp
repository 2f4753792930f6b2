// Region filters: passthrough, axis-aligned box in any frame, oriented box, and the grid-keeping mask.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"

namespace recal {

namespace {

// A box test in the box's frame: p_box = R p + t, then min <= p_box <= max (double, so bounds are exact).
struct BoxTest {
  Eigen::Matrix3d R;
  Eigen::Vector3d t, min, max;

  bool operator()(const Eigen::Vector3f& p) const {
    const Eigen::Vector3d q = R * p.cast<double>() + t;
    return (q.array() >= min.array()).all() && (q.array() <= max.array()).all();
  }
};

BoxTest aligned_test(const AlignedBox& box, const Eigen::Isometry3d& T_box_cloud, const char* what) {
  if (box.min.hasNaN() || box.max.hasNaN()) throw Error(std::string(what) + ": box bound is NaN", ErrorKind::kUsage);
  if (!T_box_cloud.matrix().allFinite()) {
    throw Error(std::string(what) + ": box transform is not finite", ErrorKind::kUsage);
  }
  return {T_box_cloud.linear(), T_box_cloud.translation(), box.min, box.max};
}

BoxTest oriented_test(const OrientedBox& box, const char* what) {
  if (!box.half_size_m.allFinite() || !box.T_frame_box.matrix().allFinite()) {
    throw Error(std::string(what) + ": oriented box is not finite", ErrorKind::kUsage);
  }
  const Eigen::Isometry3d T_box_frame = box.T_frame_box.inverse();
  return {T_box_frame.linear(), T_box_frame.translation(), -box.half_size_m, box.half_size_m};
}

template <class Keep>
PointCloud select_if(const PointCloud& cloud, Keep keep) {
  cloud.check_consistent("filter input");
  std::vector<std::size_t> indices;
  indices.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (cloud.is_valid(i) && p.allFinite() && keep(p)) indices.push_back(i);
  }
  return select(cloud, indices);
}

void mask_if_outside(PointCloud& cloud, const BoxTest& inside, const char* what) {
  cloud.check_consistent(what);
  if (!cloud.organized()) {
    throw Error(std::string(what) + ": needs an organized cloud (use crop_box for unorganized ones)",
                ErrorKind::kUsage);
  }
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid[i]) continue;
    if (cloud.points[i].allFinite() && inside(cloud.points[i])) continue;
    cloud.valid[i] = 0;
    cloud.points[i].setConstant(kNan);
    if (cloud.has_normals()) cloud.normals[i].setConstant(kNan);
    if (cloud.has_covariances()) cloud.covariances[i].setZero();
  }
}

}  // namespace

PointCloud passthrough(const PointCloud& cloud, int axis, float min, float max) {
  if (axis < 0 || axis > 2) {
    throw Error("passthrough: axis must be 0, 1 or 2 (x, y, z), got " + std::to_string(axis), ErrorKind::kUsage);
  }
  if (std::isnan(min) || std::isnan(max)) throw Error("passthrough: bound is NaN", ErrorKind::kUsage);
  return select_if(cloud, [axis, min, max](const Eigen::Vector3f& p) { return p[axis] >= min && p[axis] <= max; });
}

PointCloud crop_box(const PointCloud& cloud, const AlignedBox& box, const Eigen::Isometry3d& T_box_cloud) {
  return select_if(cloud, aligned_test(box, T_box_cloud, "crop_box"));
}

PointCloud crop_box(const PointCloud& cloud, const OrientedBox& box) {
  return select_if(cloud, oriented_test(box, "crop_box"));
}

void mask_outside_box(PointCloud& organized, const AlignedBox& box, const Eigen::Isometry3d& T_box_cloud) {
  mask_if_outside(organized, aligned_test(box, T_box_cloud, "mask_outside_box"), "mask_outside_box");
}

void mask_outside_box(PointCloud& organized, const OrientedBox& box) {
  mask_if_outside(organized, oriented_test(box, "mask_outside_box"), "mask_outside_box");
}

}  // namespace recal
