#pragma once
// PCL's registration as an integrator would run it on the cases of `recal experiment generalization`: coarse to fine
// over voxel-downsampled clouds, from the identity, with the settings of bench/peers/generalization_open3d.py's
// Open3D runner (4, 2, 1 cm voxels; normals from the 30 nearest points within 3 voxels; correspondences within
// 2.5 voxels; at most 60 iterations per scale), one thread.
//
// Units: metres. Frames: T_target_source maps source coordinates into the target frame (here the current camera's
// cloud into the reference camera's frame).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

namespace recal::peers {

using XyzCloud = pcl::PointCloud<pcl::PointXYZ>;

struct PclRegistration {
  /// PCL's single-precision result, projected onto the rotations (it can be a few 1e-7 from orthonormal).
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  /// Share of the finest scale's source points whose nearest target point lies within that scale's correspondence
  /// distance after the final pose (Open3D's `fitness`).
  double fitness = 0;
};

/// IterativeClosestPointWithNormals (TransformationEstimationPointToPlaneLLS, target normals) at each scale, each
/// starting from the pose the coarser one ended at. Stops a scale when an update moves less than 1e-6 m (and turns
/// less than single precision resolves) or the correspondences' MSE changes by less than 1e-12 m^2 (PCL's default;
/// Open3D's runner stops when the inlier share and the RMSE stop changing), or after 60 iterations.
PclRegistration pcl_point_to_plane(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target);

/// GeneralizedIterativeClosestPoint at each scale, PCL estimating its own covariances (20 nearest points) and
/// stopping by its own test (no rotation entry of the pose changing by more than 1e-5 and no translation entry by
/// more than 1e-5 m; PCL's defaults, 2e-3 and 5e-4 m, stop while an iteration still moves the pose by up to half a
/// millimetre) or after 60 outer iterations per scale.
PclRegistration pcl_gicp(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target);

}  // namespace recal::peers
