#pragma once
// The filters of the source study and of the preprocessing stage, all on plain clouds [m].
// Every filter returns a new unorganized cloud (attributes kept) unless it says it keeps the grid.

#include <Eigen/Geometry>

#include "recal/core/box.hpp"
#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal {

/// Passthrough: keeps points with min <= p[axis] <= max (axis 0, 1, 2 = x, y, z).
PointCloud passthrough(const PointCloud& cloud, int axis, float min, float max);
/// Keeps points inside `box`, given in the frame `T_cloud_box` maps from (pass T_camera_world for a world box).
PointCloud crop_box(const PointCloud& cloud, const AlignedBox& box,
                    const Eigen::Isometry3d& T_box_cloud = Eigen::Isometry3d::Identity());
PointCloud crop_box(const PointCloud& cloud, const OrientedBox& box);
/// As crop_box, but keeps the grid: points outside become invalid.
void mask_outside_box(PointCloud& organized, const AlignedBox& box, const Eigen::Isometry3d& T_box_cloud);

/// Voxel grid: one point per occupied voxel of edge `voxel_m`, the centroid of its points (attributes averaged,
/// normals renormalised). Deterministic order (by voxel key).
PointCloud voxel_grid(const PointCloud& cloud, float voxel_m);

/// Statistical outlier removal: drops points whose mean distance to their k nearest neighbours exceeds
/// mean + n_sigma * stddev of that quantity over the cloud.
PointCloud statistical_outlier_removal(const PointCloud& cloud, int k, float n_sigma);
/// Radius outlier removal: drops points with fewer than `min_neighbors` others within `radius_m`.
PointCloud radius_outlier_removal(const PointCloud& cloud, float radius_m, int min_neighbors);

/// 3x3 median of the valid depths around each pixel (invalid pixels stay invalid; a pixel with fewer than
/// `min_valid` valid neighbours becomes invalid). Raw depth units in and out.
DepthImage median_filter_depth(const DepthImage& depth, const Calibration& calibration, int min_valid = 5);

}  // namespace recal
