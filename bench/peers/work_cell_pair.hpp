#pragma once
// The Kinect v2 frame pair of the peer comparison: recal's simulator (include/recal/sim) renders its filled-bench
// work cell before and after a camera bump, with the Kinect v2 sensor model (axial noise after Fankhauser et al.
// 2015, mixed pixels at depth edges, invalid returns, 1 mm quantisation) through Intrinsics::kinect_v2() and its
// lens distortion; recal's Backprojector turns each depth image into an organized 512 x 424 cloud.
//
// Frames: both clouds are in their own camera frame. T_reference_moved maps the bumped camera's cloud (registration
// source) into the reference camera's frame (registration target): the simulator's ground truth.

#include <Eigen/Geometry>
#include <string>

#include "recal/core/calibration.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal::peers {

struct WorkCellPair {
  Calibration calibration;  ///< the reference recording's: kinect_v2 intrinsics, 1 mm depth units, T_world_camera
  PointCloud reference;     ///< organized, camera frame of the reference view [m]
  PointCloud moved;         ///< organized, camera frame of the bumped view [m]
  Eigen::Isometry3d T_reference_moved = Eigen::Isometry3d::Identity();  ///< ground truth
};

/// The simulator's camera-bump scenario with `motion` (its syntax: "tx=0.02,ty=-0.015,rz_deg=2", translation in
/// room axes [m], rotation vector in degrees about the camera centre). Deterministic for a seed.
WorkCellPair make_work_cell_pair(const std::string& motion, unsigned seed = 1);

}  // namespace recal::peers
