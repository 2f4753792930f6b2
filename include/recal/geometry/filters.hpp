#pragma once
// The filters of the source study and of the preprocessing stage, all on plain clouds [m].
// Every filter returns a new unorganized cloud (attributes kept) unless it says it keeps the grid. Invalid and
// non-finite points never pass a filter. Filters are pure functions of their input: safe to call concurrently on
// different (or the same, unmodified) clouds. Results never depend on num_threads.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "recal/core/box.hpp"
#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal {

/// Passthrough: keeps points with min <= p[axis] <= max [m] (axis 0, 1, 2 = x, y, z). Throws recal::Error for
/// another axis or a NaN bound; min > max keeps nothing.
PointCloud passthrough(const PointCloud& cloud, int axis, float min, float max);
/// Keeps points p with box.min <= T_box_cloud * p <= box.max: `box` is given in frame "box" and T_box_cloud maps
/// the cloud's frame into it (for a world-frame workspace and a camera-frame cloud pass T_world_camera). Bounds may
/// be infinite (a half-space, e.g. "above the floor"); a NaN bound throws recal::Error.
PointCloud crop_box(const PointCloud& cloud, const AlignedBox& box,
                    const Eigen::Isometry3d& T_box_cloud = Eigen::Isometry3d::Identity());
/// Keeps points inside an oriented box placed in the cloud's frame (box.T_frame_box maps box to cloud frame).
PointCloud crop_box(const PointCloud& cloud, const OrientedBox& box);
/// As crop_box, but keeps the grid: points outside become invalid (NaN position and normal, zero covariance,
/// valid = 0; intensities and colours stay). Throws recal::Error for an unorganized cloud.
void mask_outside_box(PointCloud& organized, const AlignedBox& box, const Eigen::Isometry3d& T_box_cloud);
void mask_outside_box(PointCloud& organized, const OrientedBox& box);

/// Voxel grid: one point per occupied voxel of edge `voxel_m` [m], the centroid of its points. The grid is anchored
/// at the origin of the cloud's frame (voxel (i, j, l) covers [i, i+1) x [j, j+1) x [l, l+1) times voxel_m), so two
/// clouds of one scene share voxel boundaries. Attributes are averaged: intensities, colours (rounded),
/// covariances (the mean of the per-point matrices), normals (the finite ones, renormalised; NaN if none).
/// Output order is deterministic: by voxel, z index slowest, then y, then x. Throws recal::Error for voxel_m <= 0.
PointCloud voxel_grid(const PointCloud& cloud, float voxel_m);

/// Statistical outlier removal: for each point the mean distance to its k nearest other points; points whose
/// mean exceeds mean + n_sigma * stddev of that quantity over the cloud (sample stddev) are dropped.
PointCloud statistical_outlier_removal(const PointCloud& cloud, int k, float n_sigma, int num_threads = 1);
/// Radius outlier removal: drops points with fewer than `min_neighbors` other points closer than `radius_m`.
PointCloud radius_outlier_removal(const PointCloud& cloud, float radius_m, int min_neighbors, int num_threads = 1);

/// 3x3 median of the valid depths around each pixel (invalid pixels stay as they are; a valid pixel with fewer than
/// `min_valid` valid values in its window, itself included, becomes invalid: it gets the calibration's first
/// invalid code). For an even count the lower of the two middle values is taken, so every output is a depth that
/// was measured. The window is clipped at the image border. Raw depth units in and out. Throws recal::Error
/// unless 1 <= min_valid <= 9 and the calibration has a code it treats as invalid.
DepthImage median_filter_depth(const DepthImage& depth, const Calibration& calibration, int min_valid = 5);
/// The same median at one pixel (e.g. to lift a keypoint to 3D), whether or not the pixel itself is valid;
/// nothing when fewer than `min_valid` values in the window are valid. Throws for (u, v) outside the image.
std::optional<std::uint16_t> median_depth_3x3(const DepthImage& depth, const Calibration& calibration, int u, int v,
                                              int min_valid = 5);

}  // namespace recal
