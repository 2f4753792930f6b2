// Consistent normal orientation without a viewpoint: Hoppe et al. (1992), sec. 3.3, signed by the centroid.
//
// The k-nearest-neighbour graph of the points with a normal, each edge (i, j) costing 1 - |n_i . n_j|, is spanned by
// a minimum spanning tree (Prim, from the lowest index of each connected part); walking it, a normal is flipped
// where it disagrees with its parent's. The tree prefers edges between nearly parallel normals, so the orientation
// travels across smooth regions before it has to cross a crease. Each connected part is then signed as a whole by
// its flux about the cloud's centroid (see normals.hpp).

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <tuple>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

// Symmetric adjacency of the k-NN graph in compressed rows: the neighbours of member m are
// targets[offsets[m] .. offsets[m + 1]).
struct Graph {
  std::vector<std::size_t> offsets;
  std::vector<std::uint32_t> targets;
};

Graph knn_graph(const std::vector<Eigen::Vector3f>& points, int k, float max_radius_m, int num_threads) {
  const std::size_t n = points.size();
  const std::size_t per_point = static_cast<std::size_t>(k);
  const KdTree tree(points);
  const float max_radius_sq =
      max_radius_m > 0 ? max_radius_m * max_radius_m : std::numeric_limits<float>::infinity();
  // Each point's own neighbours first (in parallel, one slot row per point), then both directions of every edge.
  std::vector<std::uint32_t> nearest(n * per_point);
  std::vector<std::uint32_t> count(n, 0);
  const auto total = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel num_threads(num_threads) if (num_threads > 1 && n >= 2048)
  {
    std::vector<Neighbor> found;
#pragma omp for schedule(static)
    for (std::ptrdiff_t mm = 0; mm < total; ++mm) {
      const auto m = static_cast<std::size_t>(mm);
      tree.knn(points[m], per_point + 1, found);  // + 1: the point itself comes back too
      for (const Neighbor& nb : found) {
        if (nb.index == m || nb.distance_sq > max_radius_sq || count[m] == per_point) continue;
        nearest[m * per_point + count[m]++] = nb.index;
      }
    }
  }
  Graph graph;
  graph.offsets.assign(n + 1, 0);
  for (std::size_t m = 0; m < n; ++m) {
    for (std::uint32_t e = 0; e < count[m]; ++e) {
      ++graph.offsets[m + 1];
      ++graph.offsets[nearest[m * per_point + e] + 1];
    }
  }
  for (std::size_t m = 0; m < n; ++m) graph.offsets[m + 1] += graph.offsets[m];
  graph.targets.resize(graph.offsets[n]);
  std::vector<std::size_t> next(graph.offsets.begin(), graph.offsets.end() - 1);
  for (std::size_t m = 0; m < n; ++m) {
    for (std::uint32_t e = 0; e < count[m]; ++e) {
      const std::uint32_t other = nearest[m * per_point + e];
      graph.targets[next[m]++] = other;
      graph.targets[next[other]++] = static_cast<std::uint32_t>(m);
    }
  }
  return graph;
}

}  // namespace

void orient_normals_consistently(PointCloud& cloud, int k, float max_radius_m, int num_threads) {
  cloud.check_consistent("orient_normals_consistently");
  if (!cloud.has_normals()) throw Error("orient_normals_consistently: the cloud has no normals", ErrorKind::kUsage);
  if (k < 1) throw Error("orient_normals_consistently: k must be at least 1", ErrorKind::kUsage);
  if (!(max_radius_m >= 0) || !std::isfinite(max_radius_m)) {
    throw Error("orient_normals_consistently: max_radius_m must be finite and >= 0", ErrorKind::kUsage);
  }
  std::vector<std::size_t> members;  // cloud indices of the points that take part
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i) || !cloud.points[i].allFinite() || !cloud.normals[i].allFinite()) continue;
    members.push_back(i);
    points.push_back(cloud.points[i]);
  }
  const std::size_t n = members.size();
  if (n == 0) return;
  const Graph graph = knn_graph(points, k, max_radius_m, num_threads > 0 ? num_threads : 1);
  auto normal = [&](std::uint32_t m) -> Eigen::Vector3f& { return cloud.normals[members[m]]; };

  // Prim's algorithm; a heap entry is (cost, member, parent), so ties resolve by index and the tree is the same on
  // every run.
  using Entry = std::tuple<float, std::uint32_t, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> frontier;
  constexpr std::uint32_t kUnreached = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> part(n, kUnreached);
  std::vector<double> flux;  // per connected part: sum (p - c) . n
  auto reach = [&](std::uint32_t m) {
    for (std::size_t e = graph.offsets[m]; e < graph.offsets[m + 1]; ++e) {
      const std::uint32_t other = graph.targets[e];
      if (part[other] == kUnreached) frontier.emplace(1.0f - std::abs(normal(m).dot(normal(other))), other, m);
    }
  };
  for (std::uint32_t root = 0; root < n; ++root) {
    if (part[root] != kUnreached) continue;
    part[root] = static_cast<std::uint32_t>(flux.size());
    flux.push_back(0.0);
    reach(root);
    while (!frontier.empty()) {
      const auto [cost, m, parent] = frontier.top();
      frontier.pop();
      if (part[m] != kUnreached) continue;
      part[m] = part[root];
      if (normal(parent).dot(normal(m)) < 0) normal(m) = -normal(m);
      reach(m);
    }
  }

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points) centroid += p.cast<double>();
  centroid /= static_cast<double>(n);
  for (std::uint32_t m = 0; m < n; ++m) {
    flux[part[m]] += (points[m].cast<double>() - centroid).dot(normal(m).cast<double>());
  }
  for (std::uint32_t m = 0; m < n; ++m) {
    if (flux[part[m]] < 0) normal(m) = -normal(m);
  }
}

}  // namespace recal
