#pragma once
// Depth image -> organized point cloud in the camera frame (or the world frame).
//
// p_camera(u, v) = depth(u, v) * depth_scale_m * ray(u, v), with ray from the calibration's RayTable (distortion
// removed once per camera, not per frame). Pixels with an invalid code or outside the depth range are invalid
// (NaN, valid = 0). The cloud keeps the 512x424 (or whatever) grid so that projective association can use it.

#include <Eigen/Geometry>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/ray_table.hpp"

namespace recal {

class Backprojector {
 public:
  /// Builds the ray table and the validity lookup for this calibration.
  explicit Backprojector(const Calibration& calibration);

  /// Organized cloud in the camera frame; IR becomes the intensity attribute when given. Reuses `out`'s storage, so
  /// calling it per frame with the same `out` allocates nothing. Throws recal::Error if sizes disagree.
  void backproject(const DepthImage& depth, PointCloud& out, const IrImage* ir = nullptr) const;
  PointCloud backproject(const Frame& frame) const;

  const RayTable& rays() const { return rays_; }
  const Calibration& calibration() const { return calibration_; }

 private:
  Calibration calibration_;
  RayTable rays_;
};

/// One-off convenience: backprojects `frame` and maps it by `T_target_camera` (e.g. T_world_camera).
PointCloud backproject(const Frame& frame, const Calibration& calibration,
                       const Eigen::Isometry3d& T_target_camera = Eigen::Isometry3d::Identity());

}  // namespace recal
