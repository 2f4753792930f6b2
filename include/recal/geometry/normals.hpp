#pragma once
// Surface normals and local covariances (the per-point shape that NICP and GICP use).
//
// Unorganized clouds: PCA of the k nearest neighbours (kd-tree). Organized clouds: the same PCA over a small pixel
// window, skipping neighbours across depth discontinuities - no tree needed, which is the fast path for frames.
// Normals are oriented towards `viewpoint` (the camera centre in the cloud's frame). Points whose neighbourhood is
// too small get a NaN normal and are skipped by the registration.
// Results do not depend on num_threads.

#include <Eigen/Core>

#include "recal/core/point_cloud.hpp"

namespace recal {

struct NormalOptions {
  int k = 20;                     ///< neighbours for unorganized clouds
  float max_radius_m = 0.0f;      ///< ignore neighbours farther than this (0: no limit)
  int window_radius_px = 2;       ///< organized: (2r+1)^2 window
  float max_depth_jump_m = 0.05f; ///< organized: neighbours whose depth differs more are on another surface
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< normals point towards it
  int num_threads = 1;
};

/// Fills cloud.normals (one per point; NaN where undefined).
void estimate_normals(PointCloud& cloud, const NormalOptions& options = {});

struct CovarianceOptions {
  int k = 20;                  ///< neighbours (unorganized), as in Segal et al. 2009
  int window_radius_px = 2;    ///< organized window
  float max_depth_jump_m = 0.05f;
  /// GICP regularisation (Segal et al. 2009, sec. III-B): eigenvalues replaced by (1, 1, epsilon) in the local
  /// frame, so each covariance models a small plane patch. 0 keeps the raw sample covariance.
  float plane_epsilon = 1e-3f;
  int num_threads = 1;
};

/// Fills cloud.covariances (one per point; zero matrices where undefined) and, when missing, cloud.normals.
void estimate_covariances(PointCloud& cloud, const CovarianceOptions& options = {});

}  // namespace recal
