#include "recal/pipeline/depth_consistency.hpp"

#include <cmath>

#include "recal/core/error.hpp"
#include "recal/features/depth_noise.hpp"

namespace recal {

double ConsistencyCounts::consistent_rmse_m() const {
  return consistent == 0 ? 0.0 : std::sqrt(sum_sq_residual_m2 / static_cast<double>(consistent));
}

ConsistencyCounts compare_with_reference(const PointCloud& current, const Eigen::Isometry3d& T_reference_current,
                                         const PointCloud& reference, const Intrinsics& camera,
                                         const ConsistencyOptions& options) {
  if (!reference.organized() || reference.width != static_cast<std::size_t>(camera.width) ||
      reference.height != static_cast<std::size_t>(camera.height)) {
    throw Error("depth consistency: the reference cloud must be organized on the camera's pixel grid",
                ErrorKind::kUsage);
  }
  if (!reference.has_normals()) throw Error("depth consistency: the reference cloud needs normals", ErrorKind::kUsage);
  const int stride = std::max(1, options.stride);
  const Eigen::Matrix3f R = T_reference_current.linear().cast<float>();
  const Eigen::Vector3f t = T_reference_current.translation().cast<float>();
  const std::vector<std::uint8_t>* mask = options.reference_mask;

  ConsistencyCounts counts;
  const std::size_t rows = current.organized() ? current.height : 1;
  const std::size_t cols = current.organized() ? current.width : current.size();
  const std::size_t row_step = current.organized() ? static_cast<std::size_t>(stride) : 1;
  for (std::size_t row = 0; row < rows; row += row_step) {
    for (std::size_t col = 0; col < cols; col += (current.organized() ? static_cast<std::size_t>(stride) : 1)) {
      const std::size_t i = row * cols + col;
      if (!current.is_valid(i)) continue;
      const Eigen::Vector3f p = R * current.points[i] + t;
      if (!(p.z() > 0.05f)) {
        ++counts.outside;
        continue;
      }
      const Eigen::Vector2d pixel = camera.project(p.cast<double>());
      const int u = static_cast<int>(std::lround(pixel.x())), v = static_cast<int>(std::lround(pixel.y()));
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) {
        ++counts.outside;
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(v) * reference.width + static_cast<std::size_t>(u);
      const bool masked_in = mask == nullptr || ((*mask)[j] != 0) != options.invert_mask;
      const Eigen::Vector3f& n = reference.normals[j];
      if (!reference.valid[j] || !masked_in || !n.allFinite()) {
        ++counts.outside;
        continue;
      }
      const Eigen::Vector3f& q = reference.points[j];
      const double tau = options.noise_factor * kinect_axial_sigma_m(q.z()) + options.margin_m;
      const Eigen::Vector3f d = p - q;
      const double plane_distance = n.dot(d);
      // A point may slide along the surface by about a pixel footprint (z / f) and still be the same surface; far
      // beyond that, a small plane distance only means the two points share a plane, not a place.
      const double footprint_m = q.z() / camera.fx;
      ++counts.compared;
      if (std::abs(plane_distance) <= tau && d.norm() <= tau + 4 * footprint_m) {
        ++counts.consistent;
        counts.sum_sq_residual_m2 += plane_distance * plane_distance;
      } else if (p.norm() < q.norm()) {
        ++counts.in_front;
      } else {
        ++counts.behind;
      }
    }
  }
  return counts;
}

}  // namespace recal
