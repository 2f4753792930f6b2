#include "recal/pipeline/depth_consistency.hpp"

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

double ConsistencyOptions::tau_m(double z_m) const { return noise_factor * noise.sigma_m(z_m) + margin_m; }

double ConsistencyOptions::gross_m(double z_m) const { return std::max(gross_min_m, gross_factor * tau_m(z_m)); }

double ConsistencyCounts::consistent_rmse_m() const {
  return consistent == 0 ? 0.0 : std::sqrt(sum_sq_residual_m2 / static_cast<double>(consistent));
}

DepthRelation classify_depth(const Eigen::Vector3f& p, const Eigen::Vector3f& q, const Eigen::Vector3f& n, double fx,
                             const ConsistencyOptions& options, double& plane_distance_m) {
  const Eigen::Vector3f d = p - q;
  const double distance = d.norm();
  plane_distance_m = n.dot(d);
  const double tau = options.tau_m(q.z());
  // A point may slide along the surface by about a pixel footprint (z / f) and still be the same surface; far
  // beyond that, a small plane distance only means the two points share a plane, not a place.
  const double footprint_m = q.z() / fx;
  if (std::abs(plane_distance_m) <= tau && distance <= tau + 4 * footprint_m) return DepthRelation::kConsistent;
  return distance <= options.gross_m(q.z()) ? DepthRelation::kNearMiss : DepthRelation::kUnrelated;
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
  const std::size_t stride = static_cast<std::size_t>(std::max(1, options.stride));
  const Eigen::Matrix3f R = T_reference_current.linear().cast<float>();
  const Eigen::Vector3f translation = T_reference_current.translation().cast<float>();
  const std::vector<std::uint8_t>* mask = options.reference_mask;

  ConsistencyCounts counts;
  const int tile = std::max(1, options.tile_size_px);
  const int tiles_x = (camera.width + tile - 1) / tile, tiles_y = (camera.height + tile - 1) / tile;
  std::vector<std::uint32_t> tile_consistent(static_cast<std::size_t>(tiles_x * tiles_y), 0);
  std::vector<std::uint32_t> tile_near(tile_consistent.size(), 0);

  const bool grid = current.organized();
  const std::size_t rows = grid ? current.height : 1;
  const std::size_t cols = grid ? current.width : current.size();
  const std::size_t step = grid ? stride : 1;
  for (std::size_t row = 0; row < rows; row += step) {
    for (std::size_t col = 0; col < cols; col += step) {
      const std::size_t i = row * cols + col;
      if (!current.is_valid(i) || !current.points[i].allFinite()) continue;
      const Eigen::Vector3f p = R * current.points[i] + translation;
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
      if (!reference.valid[j] || !masked_in || !reference.normals[j].allFinite()) {
        ++counts.outside;
        continue;
      }
      double plane_distance = 0;
      const DepthRelation relation =
          classify_depth(p, reference.points[j], reference.normals[j], camera.fx, options, plane_distance);
      const std::size_t tile_index = static_cast<std::size_t>((v / tile) * tiles_x + u / tile);
      ++counts.compared;
      switch (relation) {
        case DepthRelation::kConsistent:
          ++counts.consistent;
          ++tile_consistent[tile_index];
          counts.sum_sq_residual_m2 += plane_distance * plane_distance;
          break;
        case DepthRelation::kNearMiss:
          ++counts.near_miss;
          ++tile_near[tile_index];
          break;
        case DepthRelation::kUnrelated:
          ++counts.unrelated;
          break;
      }
    }
  }
  for (std::size_t k = 0; k < tile_consistent.size(); ++k) {
    const std::size_t n = tile_consistent[k] + tile_near[k];
    if (n < options.min_tile_points) continue;
    ++counts.tiles_judged;
    counts.tiles_agreeing += tile_consistent[k] >= options.tile_agreement * static_cast<double>(n);
  }
  return counts;
}

}  // namespace recal
