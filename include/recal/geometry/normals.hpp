#pragma once
// Surface normals and local covariances (the per-point shape that NICP and GICP use).
//
// Unorganized clouds: PCA of the k nearest neighbours (kd-tree). Organized clouds: the same PCA over a small pixel
// window, skipping neighbours across depth discontinuities - no tree needed, which is the fast path for frames.
// Normals are oriented towards `viewpoint` (the camera centre in the cloud's frame). Points whose neighbourhood is
// too small get a NaN normal and are skipped by the registration.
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

struct NormalOptions {
  int k = 20;                     ///< neighbours for unorganized clouds (the query point included)
  float max_radius_m = 0.0f;      ///< ignore neighbours farther than this [m] (0: no limit)
  int window_radius_px = 2;       ///< organized: (2r+1)^2 window
  /// Organized: neighbours farther than this from the query point (3D distance [m]) are on another surface. The
  /// 3D distance is at least the depth difference, and it works in any frame (camera or world).
  float max_depth_jump_m = 0.05f;
  int min_neighbors = 3;          ///< fewer points (the query point included) -> NaN normal
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< normals point towards it [m, cloud frame]
  int num_threads = 1;
};

/// Fills cloud.normals (one per point; NaN where undefined or the point is invalid). Throws recal::Error for
/// an inconsistent cloud or options (k < 1, window_radius_px < 1, negative distances).
void estimate_normals(PointCloud& cloud, const NormalOptions& options = {});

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
  int num_threads = 1;
};

/// Fills cloud.covariances (one per point; zero matrices where undefined or invalid) and, when the cloud has no
/// normals yet, cloud.normals from the same fit (existing normals are left as they are).
void estimate_covariances(PointCloud& cloud, const CovarianceOptions& options = {});

}  // namespace recal
