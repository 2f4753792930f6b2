#pragma once
// k-d tree over 3D points (nanoflann), used for nearest-neighbour association, normals and outlier filters.
//
// The tree keeps its own compact copy of the valid points, so the cloud it was built from may change or go away.
// Indices returned are indices into that original cloud. Queries are const and safe to run from many threads at
// once on the same tree; building is not.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "recal/core/point_cloud.hpp"

namespace recal {

struct Neighbor {
  std::uint32_t index = 0;   ///< into the cloud the tree was built from
  float distance_sq = 0.0f;  ///< [m^2]
};

class KdTree {
 public:
  KdTree();
  /// Indexes the valid, finite points of `cloud`. `leaf_size` trades build time against query time.
  explicit KdTree(const PointCloud& cloud, int leaf_size = 12);
  /// Indexes all finite points of `points`.
  explicit KdTree(const std::vector<Eigen::Vector3f>& points, int leaf_size = 12);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  /// Number of indexed points.
  std::size_t size() const;
  bool empty() const { return size() == 0; }

  /// The closest point, or false when the tree is empty or none lies within sqrt(max_distance_sq).
  bool nearest(const Eigen::Vector3f& query, Neighbor& out,
               float max_distance_sq = std::numeric_limits<float>::infinity()) const;
  /// The closest point within sqrt(max_distance_sq), as nearest() finds it, and in `second_distance_sq` the squared
  /// distance of the second closest point (max_distance_sq when no other lies within the bound): every other point
  /// is at least that far from `query`. False (and `second_distance_sq` untouched) when none lies within the bound.
  bool nearest_two(const Eigen::Vector3f& query, Neighbor& out, float& second_distance_sq,
                   float max_distance_sq = std::numeric_limits<float>::infinity()) const;
  /// Up to k nearest points, closest first, written to `out` (resized). Returns the count.
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const;
  /// All points within `radius` [m], closest first when `sorted`. Returns the count.
  std::size_t radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
                     bool sorted = true) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recal
