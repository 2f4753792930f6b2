#pragma once
// Does a posed current frame agree with the reference? The independent check behind the verdict, the automatic
// mode choice and the bump monitor.
//
// Each current point p (current camera frame) is mapped into the reference camera, p' = T_reference_current p,
// projected into the reference image, and compared with the reference point q and normal n at that pixel:
//   consistent  |n . (p' - q)| <= tau(z)                       the same surface, within the sensor noise
//   in front    p' is closer to the camera than q by > tau(z)   something new in view: a person, a moved object -
//                                                               or a wrong pose
//   behind      p' lies beyond q by > tau(z)                    a surface the reference saw through: only parallax
//                                                               (disocclusion), a removed object - or a wrong pose
// with tau(z) = noise_factor x sigma_z(z) + margin_m (sigma_z: Kinect v2 axial noise, depth_noise.hpp). People
// only ever add "in front", so the agreement of a pose is consistent / (consistent + behind), and a pose that is
// wrong by more than the noise turns most of the scene into "in front" or "behind".
//
// Frames: current points in the current camera frame, reference cloud in the reference camera frame [m].
// Thread-safety: pure functions.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal {

struct ConsistencyOptions {
  double noise_factor = 3.0;  ///< tau = noise_factor x sigma_z(z) + margin_m
  double margin_m = 0.002;    ///< [m] quantisation and calibration slack
  int stride = 1;             ///< compare every stride-th current pixel in each direction (organized clouds)
  /// Reference pixels with mask 0 are skipped (e.g. outside the workspace); empty: all.
  const std::vector<std::uint8_t>* reference_mask = nullptr;
  bool invert_mask = false;   ///< true: compare only where the mask is 0 (e.g. the room outside the workspace)
};

struct ConsistencyCounts {
  std::size_t compared = 0;    ///< current points that landed on a valid reference pixel
  std::size_t consistent = 0;
  std::size_t in_front = 0;
  std::size_t behind = 0;
  std::size_t outside = 0;     ///< current points that left the reference image or hit an invalid/masked pixel
  double sum_sq_residual_m2 = 0;  ///< over the consistent points [m^2]

  /// consistent / (consistent + behind): the agreement of the pose, blind to occluders. 0 with nothing compared.
  double agreement() const {
    const std::size_t n = consistent + behind;
    return n == 0 ? 0.0 : static_cast<double>(consistent) / static_cast<double>(n);
  }
  /// RMS point-to-plane residual of the consistent points [m].
  double consistent_rmse_m() const;
};

ConsistencyCounts compare_with_reference(const PointCloud& current, const Eigen::Isometry3d& T_reference_current,
                                         const PointCloud& reference, const Intrinsics& reference_camera,
                                         const ConsistencyOptions& options = {});

}  // namespace recal
