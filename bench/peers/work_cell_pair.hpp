#pragma once
// A synthetic Kinect v2 frame pair of a work cell, for the peer comparison: the same static scene seen by a camera
// before and after a bump. Each frame is ray-cast through Intrinsics::kinect_v2() (with its lens distortion) into
// a 16-bit depth image (1 mm units, Gaussian noise of 0.1 % of the depth, a few dropped pixels) and backprojected
// with recal's Backprojector, so the clouds carry the sensor's quantisation and noise, not exact surface points.
//
// Scene (world frame, z up, bench top at z = 0): a 1.6 m x 0.8 m bench with five boxes turned about z by different
// angles, the floor 0.9 m below and a back wall. Every pixel sees a surface, so a frame has ~217k points.
//
// Frames: both clouds are in their own camera frame. truth = T_reference_moved maps the moved camera's cloud
// (registration source) into the reference camera's frame (registration target).

#include <Eigen/Geometry>

#include "recal/core/calibration.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal::peers {

struct WorkCellPair {
  Calibration calibration;            ///< kinect_v2 intrinsics, 1 mm depth units, T_world_camera of the reference
  PointCloud reference;               ///< organized 512 x 424, camera frame of the reference view [m]
  PointCloud moved;                   ///< organized 512 x 424, camera frame of the bumped view [m]
  Eigen::Isometry3d T_reference_moved = Eigen::Isometry3d::Identity();  ///< ground truth
};

/// The pair for a bump of `bump` (T_reference_moved: the bumped camera's pose in the reference camera's frame).
/// Deterministic for a seed.
WorkCellPair make_work_cell_pair(const Eigen::Isometry3d& bump, unsigned seed = 11);

}  // namespace recal::peers
