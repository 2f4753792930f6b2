#pragma once
// Matching in descriptor space: a k-d tree over descriptors of any dimension (nanoflann, squared L2 distance) and
// nearest-neighbour matching of two descriptor sets, optionally mutual (i's nearest is j and j's nearest is i),
// optionally with Lowe's ratio test. Built for FPFH (33-D) but takes any dims x N float matrix.
//
// Thread-safety: FeatureIndex queries are const and safe from many threads at once; building is not.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "recal/registration/fpfh.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

class FeatureIndex {
 public:
  /// Indexes the columns i of `descriptors` (dims x N) with valid[i] != 0 and finite entries (all columns when
  /// `valid` is empty). The descriptors are copied. Throws recal::Error when `valid` has the wrong length.
  explicit FeatureIndex(const Eigen::MatrixXf& descriptors, const std::vector<std::uint8_t>& valid = {},
                        int leaf_size = 10);
  ~FeatureIndex();
  FeatureIndex(FeatureIndex&&) noexcept;
  FeatureIndex& operator=(FeatureIndex&&) noexcept;
  FeatureIndex(const FeatureIndex&) = delete;
  FeatureIndex& operator=(const FeatureIndex&) = delete;

  int dims() const;
  /// Number of indexed descriptors.
  std::size_t size() const;
  /// Up to k nearest descriptors to `query` (dims() floats), closest first; Neighbor::index is the column in the
  /// matrix the index was built from, distance_sq the squared L2 distance in descriptor units. Returns the count.
  std::size_t knn(const float* query, std::size_t k, std::vector<Neighbor>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FeatureMatchOptions {
  bool mutual = true;     ///< keep (i, j) only when i is also j's nearest source descriptor
  /// Lowe's ratio test on distances (not squared): keep a match only when nearest < ratio x second nearest.
  /// 1 disables it.
  float max_ratio = 1.0f;
  int num_threads = 1;    ///< OpenMP threads; the matches do not depend on it
};

struct FeatureMatch {
  std::uint32_t source = 0;  ///< column in the source descriptors (= source point index)
  std::uint32_t target = 0;  ///< column in the target descriptors
  float distance_sq = 0;     ///< squared descriptor distance
};

/// Nearest-neighbour matches from every valid source descriptor to the valid target descriptors, in ascending order
/// of source index. Throws recal::Error when the descriptor dimensions differ.
std::vector<FeatureMatch> match_features(const FpfhFeatures& source, const FpfhFeatures& target,
                                         const FeatureMatchOptions& options = {});

}  // namespace recal
