#pragma once
// Closed-form rigid alignment of paired points (Umeyama 1991; Arun et al. 1987): the rotation and translation that
// minimise sum w_i |T s_i - t_i|^2. Shared by point-to-point ICP (Besl & McKay 1992) and by RANSAC on matches.

#include <Eigen/Geometry>
#include <vector>

namespace recal {

/// Returns false (and leaves T untouched) when fewer than 3 pairs carry weight or the pairs are degenerate
/// (collinear: the cross-covariance has rank < 2). Accumulates in double around the centroids, so the result does
/// not depend on how far the points are from the origin. `weights` may be empty (all 1).
bool umeyama(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
             const std::vector<double>& weights, Eigen::Isometry3d& T_target_source);

/// Accumulated form, so callers can stream pairs without building arrays. Thread-safety: a plain value; one per
/// thread (partial accumulators are merged in a fixed order by the caller).
class UmeyamaAccumulator {
 public:
  void add(const Eigen::Vector3d& source, const Eigen::Vector3d& target, double weight = 1.0);
  /// Merges another accumulator (for per-thread partial sums; order of merging does not change the result beyond
  /// rounding).
  void merge(const UmeyamaAccumulator& other);
  std::size_t count() const { return count_; }
  bool solve(Eigen::Isometry3d& T_target_source) const;

 private:
  // Sums relative to a fixed reference point (the first pair) keep the accumulation well conditioned far from the
  // origin.
  bool has_reference_ = false;
  Eigen::Vector3d reference_source_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_target_ = Eigen::Vector3d::Zero();
  double weight_sum_ = 0;
  Eigen::Vector3d sum_source_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_target_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_target_source_ = Eigen::Matrix3d::Zero();  // sum w t s^T (relative coordinates)
  std::size_t count_ = 0;
};

}  // namespace recal
