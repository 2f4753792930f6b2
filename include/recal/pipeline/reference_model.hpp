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
#include "recal/features/keypoint_options.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/registration/patch_information.hpp"

namespace recal {

class KeypointRegistration;  // features/keypoint_registration.hpp (OpenCV types: not needed to use a model)
struct KeypointFrame;
namespace detail {
struct ReferenceModelAccess;  // reference_model_file.cpp: a model read back from its saved file
}

/// The coarse stage's first detector by default: FAST corners with recal's BRIEF, about half ORB's cost on the
/// simulated Kinect v2 frame and more often right for bumps up to 20 cm / 10 degrees (docs/RESULTS.md, suite);
/// single-scale and unsteered, so larger motions fall back to ORB (ReferenceOptions::fallback_detectors).
KeypointRegistrationOptions default_coarse_keypoints();

struct ReferenceOptions {
  KeypointRegistrationOptions keypoints = default_coarse_keypoints();  ///< detector, matching and RANSAC
  /// Detectors tried in order when the first (keypoints.features) gives no estimate, each with keypoints' other
  /// settings; one equal to a detector before it is skipped. ORB's scale pyramid and orientation match the larger
  /// motions and scale changes FAST + BRIEF cannot. Its cost is paid only when the detectors before it fail.
  std::vector<FeatureConfig> fallback_detectors = {FeatureConfig{}};  // orb
  /// When the calibration names a keypoint_detector (chosen by `recal experiment select-detector`), it replaces
  /// keypoints.features (keeping its num_threads); false: keypoints.features as given.
  bool detector_from_calibration = true;
  bool prepare_keypoints = true;          ///< false: coarse stage from keypoints unavailable (guess/identity only)
  NormalOptions normals;                  ///< organized-window normals of the reference cloud
  PatchOptions patches;                   ///< the patches the verdict counts the pose's information on
  /// Pixels whose world point lies within this distance outside workspace_world still count as workspace [m]: the
  /// bench edge is where most of the geometry is.
  double workspace_margin_m = 0.02;
  int num_threads = 1;
};

/// The coarse stage's detectors in the order they are tried: keypoints.features, then the fallbacks that do not
/// repeat an earlier one (each with keypoints.features' num_threads).
std::vector<FeatureConfig> coarse_detectors(const ReferenceOptions& options);

/// The keypoint settings of each coarse detector a model for `calibration` prepares, in the order they are tried:
/// coarse_detectors() after the calibration's keypoint_detector replaced keypoints.features (when
/// detector_from_calibration). Empty when prepare_keypoints is false.
std::vector<KeypointRegistrationOptions> coarse_keypoint_options(const ReferenceOptions& options,
                                                                 const Calibration& calibration);

/// One detector of the coarse stage with the reference keypoints it found.
struct ReferenceKeypoints {
  std::shared_ptr<const KeypointRegistration> registration;  ///< detector, matching and RANSAC
  std::shared_ptr<const KeypointFrame> whole_frame;          ///< lifted keypoints of the whole reference frame
  /// The same, restricted to keypoints in the workspace (bench-moved mode); whole_frame without a workspace.
  std::shared_ptr<const KeypointFrame> workspace;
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
  /// As cloud(), with every pixel outside the workspace marked invalid (the bench-moved target); cloud() itself
  /// when the calibration has no workspace. Made on each call (a copy of the cloud's size), not kept: a
  /// recalibration whose bench did not move never needs it, and a one-shot process pays for every page it touches.
  PointCloud workspace_cloud() const;
  /// 1 where the pixel's reference point lies in the workspace (all 0 without a workspace).
  const std::vector<std::uint8_t>& workspace_mask() const { return workspace_mask_; }
  bool has_workspace() const { return calibration_.workspace_world.has_value(); }
  std::size_t workspace_pixels() const { return workspace_pixels_; }

  bool has_keypoints() const { return !keypoint_detectors_.empty(); }
  /// The coarse stage's detectors in the order they are tried (empty without keypoints).
  const std::vector<ReferenceKeypoints>& keypoint_detectors() const { return keypoint_detectors_; }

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
  /// cloud() cut into planar patches (registration/patch_information.hpp), and the options they were fitted with.
  const ReferencePatches& patches() const { return patches_; }
  /// The same for workspace_cloud(): planes fitted to the workspace's pixels only.
  const ReferencePatches& workspace_patches() const { return workspace_patches_; }
  const PatchOptions& patch_options() const { return patch_options_; }

 private:
  friend struct detail::ReferenceModelAccess;
  ReferenceModel() = default;

  Calibration calibration_;
  std::shared_ptr<const Backprojector> backprojector_;
  DepthImage depth_;
  PointCloud cloud_;
  std::vector<std::uint8_t> workspace_mask_;
  std::size_t workspace_pixels_ = 0;
  std::vector<ReferenceKeypoints> keypoint_detectors_;
  double median_depth_m_ = 0;
  double measured_noise_scale_ = 0;
  ReferencePatches patches_;
  ReferencePatches workspace_patches_;
  PatchOptions patch_options_;
};

/// Per-pixel median of the valid depths of several frames (raw units); a pixel valid in fewer than half of the
/// frames is invalid (0). One frame is returned as it is.
DepthImage median_depth(const std::vector<Frame>& frames, const Calibration& calibration);

}  // namespace recal
