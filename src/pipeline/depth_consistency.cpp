#include "recal/pipeline/depth_consistency.hpp"

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

double ConsistencyCounts::consistent_rmse_m() const {
  return consistent == 0 ? 0.0 : std::sqrt(sum_sq_residual_m2 / static_cast<double>(consistent));
}

DepthClassifier::DepthClassifier(const ConsistencyOptions& options, double fx)
    : a_mm_(static_cast<float>(options.noise.a_mm)),
      b_mm_per_m_(static_cast<float>(options.noise.b_mm_per_m)),
      c_mm_per_m2_(static_cast<float>(options.noise.c_mm_per_m2)),
      noise_factor_(static_cast<float>(options.noise_factor)),
      margin_m_(static_cast<float>(options.margin_m)),
      gross_factor_(static_cast<float>(options.gross_factor)),
      gross_min_m_(static_cast<float>(options.gross_min_m)),
      inverse_fx_(static_cast<float>(1.0 / fx)) {}

namespace {

// The reference camera in single precision: the pixel a point of its frame falls on (Intrinsics::project, rounded).
class PixelProjector {
 public:
  explicit PixelProjector(const Intrinsics& camera)
      : fx_(static_cast<float>(camera.fx)),
        fy_(static_cast<float>(camera.fy)),
        cx_(static_cast<float>(camera.cx)),
        cy_(static_cast<float>(camera.cy)),
        u_max_(static_cast<float>(camera.width) - 0.5f),
        v_max_(static_cast<float>(camera.height) - 0.5f),
        distorted_(!camera.distortion.is_zero()),
        distortion_(camera.distortion) {}

  /// False when p (z > 0) falls outside the image. Pixel (0, 0) covers [-0.5, 0.5)^2.
  bool pixel(const Eigen::Vector3f& p, int& u, int& v) const {
    float x = p.x() / p.z(), y = p.y() / p.z();
    if (distorted_) distort_in_place(distortion_, distortion_.rational, x, y);
    const float pu = fx_ * x + cx_, pv = fy_ * y + cy_;
    if (!(pu > -0.5f && pv > -0.5f && pu < u_max_ && pv < v_max_)) return false;  // NaN fails too
    u = static_cast<int>(pu + 0.5f);  // positive here, so truncation rounds
    v = static_cast<int>(pv + 0.5f);
    return true;
  }

 private:
  float fx_, fy_, cx_, cy_, u_max_, v_max_;
  bool distorted_;
  DistortionF distortion_;
};

}  // namespace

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

  const PixelProjector projector(camera);
  const DepthClassifier classifier(options, camera.fx);
  ConsistencyCounts counts;
  const int tile = std::max(1, options.tile_size_px);
  const int tiles_x = (camera.width + tile - 1) / tile, tiles_y = (camera.height + tile - 1) / tile;
  std::vector<std::uint32_t> tile_consistent(static_cast<std::size_t>(tiles_x * tiles_y), 0);
  std::vector<std::uint32_t> tile_near(tile_consistent.size(), 0);
  // The tile column of every image column and the first tile of every image row: no division per point.
  std::vector<std::uint32_t> tile_of_column, tile_of_row;
  for (int u = 0; u < camera.width; ++u) tile_of_column.push_back(static_cast<std::uint32_t>(u / tile));
  for (int v = 0; v < camera.height; ++v) tile_of_row.push_back(static_cast<std::uint32_t>((v / tile) * tiles_x));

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
      int u = 0, v = 0;
      if (!projector.pixel(p, u, v)) {
        ++counts.outside;
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(v) * reference.width + static_cast<std::size_t>(u);
      const bool masked_in = mask == nullptr || ((*mask)[j] != 0) != options.invert_mask;
      if (!reference.valid[j] || !masked_in || !reference.normals[j].allFinite()) {
        ++counts.outside;
        continue;
      }
      float plane_distance = 0;
      const DepthRelation relation = classifier.classify(p, reference.points[j], reference.normals[j], plane_distance);
      const std::size_t tile_index =
          tile_of_row[static_cast<std::size_t>(v)] + tile_of_column[static_cast<std::size_t>(u)];
      ++counts.compared;
      switch (relation) {
        case DepthRelation::kConsistent:
          ++counts.consistent;
          ++tile_consistent[tile_index];
          counts.sum_sq_residual_m2 += static_cast<double>(plane_distance) * plane_distance;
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
