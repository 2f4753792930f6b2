#pragma once
// What recal keeps of the scene as it was at calibration time, computed once and reused by every recalibration
// and by the bump monitor: the reference depth (per-pixel median over the reference frames, which also drops a
// person who walked through while they were taken), its organized cloud with normals in the reference camera
// frame, which pixels see the workspace, and the IR keypoints lifted to 3D.
//
// Frames: everything here is in the reference camera frame [m] except workspace_world (world frame).
// Thread-safety: immutable after construction; any number of threads may use one model at once.

#include <cmath>
#include <memory>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/geometry/normals.hpp"

namespace recal {

struct ReferenceOptions {
  KeypointRegistrationOptions keypoints;  ///< detector, matching and RANSAC of the coarse stage
  /// When the calibration names a keypoint_detector (chosen by `recal experiment select-detector`), it replaces
  /// keypoints.features (keeping its num_threads); false: keypoints.features as given.
  bool detector_from_calibration = true;
  bool prepare_keypoints = true;          ///< false: coarse stage from keypoints unavailable (guess/identity only)
  NormalOptions normals;                  ///< organized-window normals of the reference cloud
  /// Pixels whose world point lies within this distance outside workspace_world still count as workspace [m]: the
  /// bench edge is where most of the geometry is.
  double workspace_margin_m = 0.02;
  int num_threads = 1;
};

class ReferenceModel {
 public:
  /// `frames` holds one or more frames taken at calibration time (the first one's IR gives the keypoints).
  /// Throws recal::Error when a frame's size disagrees with the calibration or there are no frames.
  ReferenceModel(const Calibration& calibration, const std::vector<Frame>& frames, const ReferenceOptions& options);

  const Calibration& calibration() const { return calibration_; }
  const Backprojector& backprojector() const { return *backprojector_; }
  /// The reference depth: per-pixel median of the valid depths of the frames (invalid where most were invalid).
  const DepthImage& depth() const { return depth_; }
  /// Organized cloud of depth(), camera frame, with normals.
  const PointCloud& cloud() const { return cloud_; }
  /// As cloud(), with every pixel outside the workspace marked invalid (the bench-moved target). Same as cloud()
  /// when the calibration has no workspace.
  const PointCloud& workspace_cloud() const { return workspace_cloud_; }
  /// 1 where the pixel's reference point lies in the workspace (all 0 without a workspace).
  const std::vector<std::uint8_t>& workspace_mask() const { return workspace_mask_; }
  bool has_workspace() const { return calibration_.workspace_world.has_value(); }
  std::size_t workspace_pixels() const { return workspace_pixels_; }

  bool has_keypoints() const { return keypoints_ != nullptr; }
  /// Lifted keypoints of the whole reference frame.
  const KeypointFrame& keypoints() const { return *keypoints_; }
  /// The same, restricted to keypoints in the workspace (bench-moved mode).
  const KeypointFrame& workspace_keypoints() const { return *workspace_keypoints_; }
  const KeypointRegistration& keypoint_registration() const { return *keypoint_registration_; }

  /// Median depth [m] of the valid reference pixels (scene scale for noise thresholds).
  double median_depth_m() const { return median_depth_m_; }
  /// Standard deviation [m] of one pixel's depth difference between a frame and the reference at the median
  /// depth: sqrt(2) x the calibration's axial noise (both frames are noisy), the yardstick of the verdict and the
  /// monitor.
  double difference_noise_m() const {
    return std::sqrt(2.0) * calibration_.depth_noise.sigma_m(median_depth_m_);
  }
  /// The reference depth's measured noise in units of the calibration's model (core/depth_noise_estimate.hpp; 0
  /// when too little of it could be measured).
  double measured_noise_scale() const { return measured_noise_scale_; }

 private:
  Calibration calibration_;
  std::shared_ptr<const Backprojector> backprojector_;
  DepthImage depth_;
  PointCloud cloud_;
  PointCloud workspace_cloud_;
  std::vector<std::uint8_t> workspace_mask_;
  std::size_t workspace_pixels_ = 0;
  std::shared_ptr<const KeypointRegistration> keypoint_registration_;
  std::shared_ptr<const KeypointFrame> keypoints_;
  std::shared_ptr<const KeypointFrame> workspace_keypoints_;
  double median_depth_m_ = 0;
  double measured_noise_scale_ = 0;
};

/// Per-pixel median of the valid depths of several frames (raw units); a pixel valid in fewer than half of the
/// frames is invalid (0). One frame is returned as it is.
DepthImage median_depth(const std::vector<Frame>& frames, const Calibration& calibration);

}  // namespace recal
