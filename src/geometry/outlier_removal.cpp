// Neighbour-statistics outlier filters (statistical and radius outlier removal), on a kd-tree of the usable points.

#include <omp.h>

#include <cmath>
#include <string>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

int resolve_threads(int num_threads) { return num_threads > 0 ? num_threads : omp_get_max_threads(); }

std::vector<std::size_t> usable_points(const PointCloud& cloud) {
  std::vector<std::size_t> usable;
  usable.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite()) usable.push_back(i);
  }
  return usable;
}

// value[j] = per_point(tree, cloud index usable[j], neighbour buffer) for every usable point, in parallel. Each
// value depends on its own query only, so the thread count cannot change it.
template <class PerPoint>
std::vector<double> per_usable_point(const PointCloud& cloud, const std::vector<std::size_t>& usable,
                                     int num_threads, PerPoint per_point) {
  const KdTree tree(cloud);
  std::vector<double> value(usable.size());
  const auto count = static_cast<std::ptrdiff_t>(usable.size());
#pragma omp parallel num_threads(resolve_threads(num_threads))
  {
    std::vector<Neighbor> neighbours;
#pragma omp for schedule(dynamic, 256)
    for (std::ptrdiff_t j = 0; j < count; ++j) {
      value[static_cast<std::size_t>(j)] = per_point(tree, usable[static_cast<std::size_t>(j)], neighbours);
    }
  }
  return value;
}

}  // namespace

PointCloud statistical_outlier_removal(const PointCloud& cloud, int k, float n_sigma, int num_threads) {
  if (k < 1) throw Error("statistical_outlier_removal: k must be at least 1", ErrorKind::kUsage);
  if (!std::isfinite(n_sigma)) throw Error("statistical_outlier_removal: n_sigma must be finite", ErrorKind::kUsage);
  cloud.check_consistent("statistical_outlier_removal input");
  const std::vector<std::size_t> usable = usable_points(cloud);
  if (usable.size() < 2) return select(cloud, usable);  // no neighbour statistics without neighbours

  // Mean distance from each point to its k nearest other points. k + 1 are asked for because the point finds
  // itself; it is skipped by index, so duplicates of it still count as neighbours at distance 0.
  const auto wanted = static_cast<std::size_t>(k) + 1;
  const std::vector<double> mean_distance =
      per_usable_point(cloud, usable, num_threads, [&](const KdTree& tree, std::size_t i, std::vector<Neighbor>& nb) {
        tree.knn(cloud.points[i], wanted, nb);
        double sum = 0;
        std::size_t used = 0;
        for (const Neighbor& n : nb) {
          if (n.index == i || used == static_cast<std::size_t>(k)) continue;
          sum += std::sqrt(static_cast<double>(n.distance_sq));
          ++used;
        }
        return sum / static_cast<double>(used);
      });

  // Mean and sample standard deviation over the cloud, summed in a fixed order.
  double sum = 0, sum_sq = 0;
  for (double d : mean_distance) sum += d;
  const double mean = sum / static_cast<double>(mean_distance.size());
  for (double d : mean_distance) sum_sq += (d - mean) * (d - mean);
  const double stddev = std::sqrt(sum_sq / static_cast<double>(mean_distance.size() - 1));
  const double threshold = mean + static_cast<double>(n_sigma) * stddev;

  std::vector<std::size_t> kept;
  kept.reserve(usable.size());
  for (std::size_t j = 0; j < usable.size(); ++j) {
    if (mean_distance[j] <= threshold) kept.push_back(usable[j]);
  }
  return select(cloud, kept);
}

PointCloud radius_outlier_removal(const PointCloud& cloud, float radius_m, int min_neighbors, int num_threads) {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) {
    throw Error("radius_outlier_removal: radius_m must be positive and finite", ErrorKind::kUsage);
  }
  cloud.check_consistent("radius_outlier_removal input");
  const std::vector<std::size_t> usable = usable_points(cloud);
  if (min_neighbors <= 0) return select(cloud, usable);

  // The min_neighbors + 1 nearest points (the point itself among them) decide: the point has enough neighbours
  // exactly when all of them but itself are closer than the radius. Bounded work, unlike a full radius search in
  // dense regions.
  const auto wanted = static_cast<std::size_t>(min_neighbors) + 1;
  const float radius_sq = radius_m * radius_m;
  const std::vector<double> close_neighbours =
      per_usable_point(cloud, usable, num_threads, [&](const KdTree& tree, std::size_t i, std::vector<Neighbor>& nb) {
        tree.knn(cloud.points[i], wanted, nb);
        std::size_t close = 0;
        for (const Neighbor& n : nb) close += (n.index != i && n.distance_sq < radius_sq);
        return static_cast<double>(close);
      });

  std::vector<std::size_t> kept;
  kept.reserve(usable.size());
  for (std::size_t j = 0; j < usable.size(); ++j) {
    if (close_neighbours[j] >= min_neighbors) kept.push_back(usable[j]);
  }
  return select(cloud, kept);
}

}  // namespace recal
