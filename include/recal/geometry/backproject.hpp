#pragma once
// Depth image -> organized point cloud in the camera frame (or the world frame).
//
// p_camera(u, v) = depth(u, v) * depth_scale_m * ray(u, v), with ray from the calibration's RayTable (distortion
// removed once per camera, not per frame). Pixels with an invalid code or outside the depth range are invalid
// (NaN, valid = 0). The cloud keeps the 512x424 (or whatever) grid so that projective association can use it.
//
// Thread-safety: a Backprojector is immutable after construction; backproject() may run from many threads at once
// as long as each writes its own output cloud.

#include <Eigen/Geometry>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/ray_table.hpp"

namespace recal {

class Backprojector {
 public:
  /// Builds the ray table and the depth lookup (raw code -> z [m] or NaN) for this calibration, which must pass
  /// Calibration::validate (throws recal::Error otherwise).
  explicit Backprojector(const Calibration& calibration);
  /// As above with the calibration's ray table computed before; throws recal::Error (kUsage) when it is of
  /// another camera.
  Backprojector(const Calibration& calibration, RayTable rays);

  /// Organized cloud in the camera frame; IR becomes the intensity attribute when given (raw amplitude as float,
  /// kept for invalid depth pixels too: the IR image is dense). Reuses `out`'s storage, so calling it per frame with
  /// the same `out` allocates nothing; normals, covariances and colours of `out` are cleared. Throws recal::Error if
  /// the depth or IR size differs from the calibration's camera.
  void backproject(const DepthImage& depth, PointCloud& out, const IrImage* ir = nullptr) const;
  /// As above, with every point mapped by `T_target_camera` (e.g. T_world_camera) in the same pass.
  void backproject(const DepthImage& depth, const Eigen::Isometry3d& T_target_camera, PointCloud& out,
                   const IrImage* ir = nullptr) const;
  /// Camera-frame cloud of a frame, with its IR as intensities and its colour (when the frame has them).
  PointCloud backproject(const Frame& frame) const;

  const RayTable& rays() const { return rays_; }
  const Calibration& calibration() const { return calibration_; }

 private:
  Calibration calibration_;
  RayTable rays_;
  std::vector<float> depth_m_;  ///< raw depth code -> z [m], NaN for invalid codes and out-of-range depths
};

/// One-off convenience: backprojects `frame` and maps it by `T_target_camera` (e.g. T_world_camera).
PointCloud backproject(const Frame& frame, const Calibration& calibration,
                       const Eigen::Isometry3d& T_target_camera = Eigen::Isometry3d::Identity());

}  // namespace recal
