#include "recal/geometry/normals.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "local_plane.hpp"
#include "recal/core/error.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

// What both estimators need to know about a neighbourhood.
struct NeighbourhoodSettings {
  int k = 20;
  float max_radius_m = 0;
  int window_radius_px = 2;
  float max_depth_jump_m = 0.05f;
  int min_neighbors = 3;
  int num_threads = 1;
};

void check_settings(const NeighbourhoodSettings& s, const char* what) {
  const std::string context = what;
  if (s.k < 1) throw Error(context + ": k must be at least 1", ErrorKind::kUsage);
  if (s.window_radius_px < 1) throw Error(context + ": window_radius_px must be at least 1", ErrorKind::kUsage);
  if (!(s.max_radius_m >= 0) || !std::isfinite(s.max_radius_m)) {
    throw Error(context + ": max_radius_m must be finite and >= 0", ErrorKind::kUsage);
  }
  if (!(s.max_depth_jump_m > 0)) throw Error(context + ": max_depth_jump_m must be positive", ErrorKind::kUsage);
}

int resolve_threads(int num_threads) { return num_threads > 0 ? num_threads : omp_get_max_threads(); }

// Calls fit(i, plane) for every point i whose plane is defined and none(i) for every other point. Each point is
// computed from its own neighbourhood only, so the schedule cannot change a result.
template <class Fit, class None>
void for_each_local_plane(const PointCloud& cloud, const NeighbourhoodSettings& s, Fit fit, None none) {
  const std::size_t n = cloud.size();
  const auto count = static_cast<std::ptrdiff_t>(n);
  const float max_radius_sq = s.max_radius_m > 0 ? s.max_radius_m * s.max_radius_m
                                                 : std::numeric_limits<float>::infinity();
  const std::vector<Eigen::Vector3f>& points = cloud.points;

  if (cloud.organized()) {
    const auto width = static_cast<std::ptrdiff_t>(cloud.width);
    const auto height = static_cast<std::ptrdiff_t>(cloud.height);
    const std::ptrdiff_t r = s.window_radius_px;
    const float jump_sq = std::min(s.max_depth_jump_m * s.max_depth_jump_m, max_radius_sq);
    const std::uint8_t* valid = cloud.valid.data();
#pragma omp parallel for schedule(dynamic, 8) num_threads(resolve_threads(s.num_threads))
    for (std::ptrdiff_t row = 0; row < height; ++row) {
      detail::LocalPlane plane;
      for (std::ptrdiff_t col = 0; col < width; ++col) {
        const std::ptrdiff_t i = row * width + col;
        const Eigen::Vector3f& p = points[static_cast<std::size_t>(i)];
        if (!valid[i] || !p.allFinite()) {
          none(static_cast<std::size_t>(i));
          continue;
        }
        detail::OffsetMoments moments(p);
        const std::ptrdiff_t v0 = std::max<std::ptrdiff_t>(0, row - r), v1 = std::min(height - 1, row + r);
        const std::ptrdiff_t u0 = std::max<std::ptrdiff_t>(0, col - r), u1 = std::min(width - 1, col + r);
        for (std::ptrdiff_t v = v0; v <= v1; ++v) {
          for (std::ptrdiff_t u = u0; u <= u1; ++u) {
            const std::ptrdiff_t j = v * width + u;
            if (!valid[j]) continue;
            const Eigen::Vector3f& q = points[static_cast<std::size_t>(j)];
            // NaN distances fail the comparison, so non-finite neighbours drop out here too.
            if ((q - p).squaredNorm() <= jump_sq) moments.add(q);
          }
        }
        if (detail::fit_local_plane(moments, s.min_neighbors, plane)) {
          fit(static_cast<std::size_t>(i), plane);
        } else {
          none(static_cast<std::size_t>(i));
        }
      }
    }
    return;
  }

  const KdTree tree(cloud);
  const auto k = static_cast<std::size_t>(s.k);
#pragma omp parallel num_threads(resolve_threads(s.num_threads))
  {
    std::vector<Neighbor> neighbours;
    neighbours.reserve(k);
    detail::LocalPlane plane;
#pragma omp for schedule(dynamic, 256)
    for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const Eigen::Vector3f& p = points[i];
      if (!cloud.is_valid(i) || !p.allFinite()) {
        none(i);
        continue;
      }
      tree.knn(p, k, neighbours);
      detail::OffsetMoments moments(p);
      for (const Neighbor& nb : neighbours) {
        if (nb.distance_sq <= max_radius_sq) moments.add(points[nb.index]);
      }
      if (detail::fit_local_plane(moments, s.min_neighbors, plane)) {
        fit(i, plane);
      } else {
        none(i);
      }
    }
  }
}

// Flips n so that it points towards the viewpoint: (viewpoint - p) . n >= 0.
Eigen::Vector3f oriented(const Eigen::Vector3d& n, const Eigen::Vector3f& p, const Eigen::Vector3f& viewpoint) {
  const Eigen::Vector3f nf = n.cast<float>();
  return (viewpoint - p).dot(nf) < 0 ? Eigen::Vector3f(-nf) : nf;
}

const Eigen::Vector3f kNanNormal = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());

// kConsistent: the fitted signs are arbitrary until orient_normals_consistently() re-signs them over a graph of
// each point's 10 nearest neighbours (Hoppe et al. use a sparse graph: more edges only add crossings), within the
// fit's own radius; in an organized cloud within the depth jump that separates surfaces.
void orient_if_consistent(PointCloud& cloud, NormalOrientation orientation, const NeighbourhoodSettings& s) {
  if (orientation != NormalOrientation::kConsistent) return;
  constexpr int kGraphNeighbours = 10;
  const float radius = cloud.organized() ? (s.max_radius_m > 0 ? std::min(s.max_radius_m, s.max_depth_jump_m)
                                                               : s.max_depth_jump_m)
                                         : s.max_radius_m;
  orient_normals_consistently(cloud, kGraphNeighbours, radius, resolve_threads(s.num_threads));
}

}  // namespace

void estimate_normals(PointCloud& cloud, const NormalOptions& options) {
  cloud.check_consistent("estimate_normals");
  const NeighbourhoodSettings s{options.k,           options.max_radius_m,  options.window_radius_px,
                                options.max_depth_jump_m, options.min_neighbors, options.num_threads};
  check_settings(s, "estimate_normals");
  cloud.normals.resize(cloud.size());
  for_each_local_plane(
      cloud, s,
      [&](std::size_t i, const detail::LocalPlane& plane) {
        cloud.normals[i] = oriented(plane.normal, cloud.points[i], options.viewpoint);
      },
      [&](std::size_t i) { cloud.normals[i] = kNanNormal; });
  orient_if_consistent(cloud, options.orientation, s);
}

void estimate_covariances(PointCloud& cloud, const CovarianceOptions& options) {
  cloud.check_consistent("estimate_covariances");
  const NeighbourhoodSettings s{options.k,           options.max_radius_m,  options.window_radius_px,
                                options.max_depth_jump_m, options.min_neighbors, options.num_threads};
  check_settings(s, "estimate_covariances");
  if (!(options.plane_epsilon >= 0 && options.plane_epsilon <= 1)) {
    throw Error("estimate_covariances: plane_epsilon must lie in [0, 1]", ErrorKind::kUsage);
  }
  const bool fill_normals = !cloud.has_normals();
  cloud.covariances.resize(cloud.size());
  if (fill_normals) cloud.normals.resize(cloud.size());
  const double epsilon = options.plane_epsilon;
  for_each_local_plane(
      cloud, s,
      [&](std::size_t i, const detail::LocalPlane& plane) {
        if (epsilon > 0) {
          // Segal et al. 2009, sec. III-B: C = R diag(eps, 1, 1) R^T with R's first column the normal, which is
          // I - (1 - eps) n n^T without the other two eigenvectors.
          const Eigen::Matrix3d C =
              Eigen::Matrix3d::Identity() - (1.0 - epsilon) * plane.normal * plane.normal.transpose();
          cloud.covariances[i] = C.cast<float>();
        } else {
          cloud.covariances[i] = plane.covariance.cast<float>();
        }
        if (fill_normals) cloud.normals[i] = oriented(plane.normal, cloud.points[i], options.viewpoint);
      },
      [&](std::size_t i) {
        cloud.covariances[i].setZero();
        if (fill_normals) cloud.normals[i] = kNanNormal;
      });
  if (fill_normals) orient_if_consistent(cloud, options.orientation, s);
}

}  // namespace recal
