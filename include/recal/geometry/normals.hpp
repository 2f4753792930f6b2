#pragma once
// Surface normals and local covariances (the per-point shape that NICP and GICP use).
//
// Unorganized clouds: PCA of the k nearest neighbours (kd-tree). Organized clouds: the same PCA over a small pixel
// window, skipping neighbours across depth discontinuities - no tree needed, which is the fast path for frames.
// Normals are oriented towards `viewpoint` (the camera centre in the cloud's frame), or, for a cloud whose sensor
// position is not known, consistently over the surface (NormalOrientation::kConsistent). Points whose neighbourhood
// is too small get a NaN normal and are skipped by the registration.
//
// The PCA accumulates neighbour offsets from the query point in double precision; the normal is the eigenvector
// of the smallest eigenvalue of the maximum-likelihood sample covariance (1/n). A neighbourhood is undefined when
// it has fewer than `min_neighbors` points (the query point counts) or is a line or a point (its two largest
// eigenvalues differ by more than 10^6).
//
// Threads: each point's result depends on its neighbourhood only, so results are bitwise identical for every
// num_threads. num_threads <= 0 uses all cores OpenMP reports. The cloud must not be modified concurrently.

#include <Eigen/Core>

#include "recal/core/point_cloud.hpp"

namespace recal {

/// How a fitted normal (defined up to sign) is signed.
enum class NormalOrientation {
  /// (viewpoint - p) . n >= 0, towards the sensor: right for a depth camera's cloud (its camera at `viewpoint`) and
  /// for any scan whose sensor position is known. A cloud moved without moving its viewpoint gets other signs.
  kTowardsViewpoint,
  /// Independent of where the cloud sits: orient_normals_consistently() after the fit (`viewpoint` unused).
  kConsistent,
};

struct NormalOptions {
  int k = 20;                     ///< neighbours for unorganized clouds (the query point included)
  float max_radius_m = 0.0f;      ///< ignore neighbours farther than this [m] (0: no limit)
  int window_radius_px = 2;       ///< organized: (2r+1)^2 window
  /// Organized: neighbours farther than this from the query point (3D distance [m]) are on another surface. The
  /// 3D distance is at least the depth difference, and it works in any frame (camera or world).
  float max_depth_jump_m = 0.05f;
  int min_neighbors = 3;          ///< fewer points (the query point included) -> NaN normal
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< normals point towards it [m, cloud frame]
  NormalOrientation orientation = NormalOrientation::kTowardsViewpoint;
  int num_threads = 1;
};

/// Fills cloud.normals (one per point; NaN where undefined or the point is invalid). Throws recal::Error for
/// an inconsistent cloud or options (k < 1, window_radius_px < 1, negative distances).
void estimate_normals(PointCloud& cloud, const NormalOptions& options = {});

/// Re-signs cloud.normals so that the result moves with the cloud: a rigidly moved copy gets the same normals,
/// rotated, whatever its distance from the origin. After Hoppe et al. (1992), sec. 3.3: each point is joined to its
/// k nearest neighbours (within max_radius_m when > 0), an edge (i, j) costing 1 - |n_i . n_j|; the sign is handed
/// along the minimum spanning tree of each connected part from its lowest-index point, flipping n_j where
/// n_i . n_j < 0, so it crosses smooth surface before it has to cross a crease. Each part is then signed as a
/// whole so that sum (p - c) . n >= 0 over its points, c the centroid of all points with a normal: for a closed
/// surface with outward normals that sum is three times the enclosed volume (divergence theorem), and a partial
/// scan of an object, whose points all lie on the side the scanner saw, gets its normals facing outwards, towards
/// where the scanner was.
/// Why not (p - c) . n >= 0 point by point: it flips wherever the surface turns towards the centroid (an ear or a
/// leg seen from its inner side, a concavity, the rim of a partial scan), and which points those are depends on how
/// much of the object each scan saw: on PCL's bun0 and bun4 scans (k = 30 within 12 mm) it points away from the
/// scanner's side at 21 % of the points, the propagation at 3.8 % and 0.3 % (tests/geometry/bunny_normals_test.cpp).
/// Points with a NaN normal keep it and take no part. Deterministic and independent of num_threads (the neighbour
/// search runs in parallel, the tree and the signs in index order). Throws recal::Error (kUsage) for a cloud
/// without normals, k < 1 or a negative radius.
void orient_normals_consistently(PointCloud& cloud, int k = 10, float max_radius_m = 0, int num_threads = 1);

struct CovarianceOptions {
  int k = 20;                  ///< neighbours (unorganized), as in Segal et al. 2009
  float max_radius_m = 0.0f;   ///< ignore neighbours farther than this [m] (0: no limit)
  int window_radius_px = 2;    ///< organized window
  float max_depth_jump_m = 0.05f;  ///< as NormalOptions::max_depth_jump_m
  int min_neighbors = 3;       ///< fewer points -> zero covariance and NaN normal
  /// GICP regularisation (Segal et al. 2009, sec. III-B): the eigenvalues of the sample covariance are replaced by
  /// (epsilon, 1, 1) [m^2] in its eigenbasis, epsilon along the normal and 1 in the tangent plane:
  ///   C = R diag(epsilon, 1, 1) R^T = I - (1 - epsilon) n n^T.
  /// Every covariance then models the same small plane patch whatever the sampling density; the common scale does
  /// not move the GICP minimum. 0 keeps the raw sample covariance (1/n, [m^2]).
  float plane_epsilon = 1e-3f;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< orientation of the normals filled in [m, cloud frame]
  NormalOrientation orientation = NormalOrientation::kTowardsViewpoint;  ///< of the normals filled in
  int num_threads = 1;
};

/// Fills cloud.covariances (one per point; zero matrices where undefined or invalid) and, when the cloud has no
/// normals yet, cloud.normals from the same fit (existing normals are left as they are).
void estimate_covariances(PointCloud& cloud, const CovarianceOptions& options = {});

}  // namespace recal
