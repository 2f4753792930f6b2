#pragma once
// Robust pose from putative 3D-3D correspondences (keypoint matches, FPFH matches, flow tracks): RANSAC with the
// 3-point Umeyama solver (Fischler & Bolles 1981), edge-length consistency pre-check on each sample (a rigid motion
// preserves distances), then least squares on the inliers. Deterministic for a seed.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace recal {

struct RansacOptions {
  double inlier_threshold_m = 0.01;  ///< |T s - t| below this is an inlier [m]
  /// Reject a sample unless every pair of its edges agrees: |(|s_i - s_j| - |t_i - t_j|)| <= this factor x
  /// inlier_threshold_m.
  double edge_length_tolerance = 2.0;
  double min_sample_spread_m = 0.01;  ///< samples whose points lie closer together than this are skipped
  int max_iterations = 10000;
  double confidence = 0.999;          ///< stop early once this probability of having seen an all-inlier sample
  int min_inliers = 6;
  std::uint64_t seed = 1;
};

struct RansacResult {
  bool success = false;                     ///< false: fewer than min_inliers agree on any pose
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  std::vector<std::uint32_t> inliers;       ///< indices into the correspondence arrays
  int iterations = 0;
  double inlier_rmse_m = 0;
};

/// source[i] corresponds to target[i].
RansacResult ransac_pose(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                         const RansacOptions& options = {});

}  // namespace recal
