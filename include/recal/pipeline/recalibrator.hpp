#pragma once
// The main job: the new extrinsic of a bumped camera (or a moved bench) from a current frame and the reference
// taken at calibration time, with a verdict on whether it can be trusted.
//
//   prepare   backproject the current frame (organized, camera frame)
//   mode      camera-moved (all static structure drives the registration) or bench-moved (only the workspace);
//             auto: the bench moved when the room outside the workspace still agrees with the reference
//   coarse    T_reference_current from IR keypoints + RANSAC, or the user's guess, or gravity (roll and pitch from
//             an accelerometer), or the identity
//   fine      dense point-to-plane registration with projective association, coarse to fine, robust kernel;
//             occluders (people, moved objects) fall out through the distance gate and the kernel
//   verdict   accepted only when the fine stage converged, the depth images agree (depth_consistency.hpp), the
//             inliers fit within the sensor noise, no direction is unconstrained and the pose covariance is small
//
// Frames: T_reference_current maps current camera coordinates into the reference camera frame and is the motion
// of the camera relative to the bench; T_world_current = T_world_reference * T_reference_current in both modes
// (the world frame is attached to the bench).
// Failure the data causes is a rejected result with a reason, never an exception; inconsistent input (a frame
// whose size differs from the calibration) is recal::Error. Thread-safety: recalibrate() is const and reentrant.

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "recal/core/frame.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/registration/registration.hpp"

namespace recal {

enum class MotionMode { kAuto, kCameraMoved, kBenchMoved };
std::string to_string(MotionMode mode);
/// "auto", "camera-moved", "bench-moved"; throws recal::Error (kUsage) otherwise.
MotionMode parse_motion_mode(const std::string& name);

enum class CoarseSource { kKeypoints, kInitialGuess, kGravity, kIdentity };
std::string to_string(CoarseSource source);

/// Limits of the verdict. Every one must hold for a result to be accepted.
struct VerdictThresholds {
  double min_agreement = 0.90;             ///< consistent / (consistent + near misses), depth_consistency.hpp
  double min_tile_agreement = 0.80;        ///< fraction of judged reference tiles that agree
  double min_overlap_fraction = 0.25;      ///< compared points / valid current points
  std::size_t min_compared_points = 3000;  ///< compared points (at the verdict's stride)
  double max_rmse_noise_ratio = 2.0;       ///< inlier RMSE / expected sensor noise at the median depth
  double max_translation_sigma_m = 0.0005; ///< 1-sigma translation uncertainty from the pose covariance [m]
  double max_rotation_sigma_deg = 0.02;    ///< 1-sigma rotation uncertainty [deg]
  double max_translation_m = 0.6;          ///< larger motions are outside what recal claims to handle [m]
  double max_rotation_deg = 50.0;          ///< [deg]
  /// Without a coarse estimate the dense stage starts at the identity, and a larger motion than this may be a
  /// neighbouring minimum that agrees with the reference just as well (measured on 7-Scenes: 7 deg of motion
  /// converged 1.8 cm off; 2.2 deg, estimated just inside an earlier 2 deg bound, 1.3 cm and 0.38 deg off):
  /// reject it as coarse_failed rather than trust it.
  double max_unconfirmed_translation_m = 0.01;  ///< [m]
  double max_unconfirmed_rotation_deg = 1.0;    ///< [deg]
  /// The frames' measured noise (core/depth_noise_estimate.hpp) widens the noise yardstick of the depth and
  /// residual checks when it exceeds the calibration's model and a coarse estimate confirms the motion, by at most
  /// this factor (a noisier sensor is judged as if it were this noisy). 1: the calibration's model only.
  double max_noise_scale = 4.0;
};

struct RecalibrationOptions {
  MotionMode mode = MotionMode::kAuto;
  std::optional<Eigen::Isometry3d> initial_T_reference_current;  ///< a user's guess; skips keypoints
  /// Accelerometer reading of the current camera (any units; only its direction counts), camera frame. Gives roll
  /// and pitch of the initial guess when keypoints fail or are disabled.
  std::optional<Eigen::Vector3d> gravity_current;
  bool use_keypoints = true;
  RegistrationMethod method = RegistrationMethod::kNicp;
  VerdictThresholds verdict;
  ConsistencyOptions consistency;  ///< noise model of the verdict's depth comparison (stride set inside)
  int num_threads = 1;
};

/// The verdict in words a user can act on.
enum class RejectReason {
  kNone,
  kTooFewPoints,        ///< the current frame has too little valid depth
  kCoarseFailed,        ///< no initial guess and the motion is too large for the fine stage alone
  kNotConverged,        ///< the fine stage did not converge
  kDegenerate,          ///< the scene does not pin down every direction (e.g. only a flat table)
  kLowOverlap,          ///< too little of the current frame lands on the reference
  kDisagreement,        ///< the posed current frame does not agree with the reference depth
  kHighResidual,        ///< the inliers fit worse than the sensor noise allows
  kUncertain,           ///< the pose covariance is too large
  kMotionTooLarge,      ///< beyond the range recal claims
};
std::string to_string(RejectReason reason);

struct RecalibrationTimings {
  double prepare_ms = 0, mode_ms = 0, coarse_ms = 0, fine_ms = 0, verdict_ms = 0, total_ms = 0;
};

struct RecalibrationResult {
  bool accepted = false;
  RejectReason reason = RejectReason::kNone;
  std::string explanation;  ///< one sentence with the numbers behind the verdict

  MotionMode mode = MotionMode::kCameraMoved;  ///< the mode that ran (auto resolved)
  CoarseSource coarse_source = CoarseSource::kIdentity;
  KeypointRegistrationStatus keypoint_status = KeypointRegistrationStatus::kTooFewKeypoints;
  int keypoint_inliers = 0;
  /// Spec of the detector behind keypoint_status (the last one tried when none gave an estimate; empty: none ran).
  std::string keypoint_detector;
  Eigen::Isometry3d T_reference_current_coarse = Eigen::Isometry3d::Identity();

  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< the new extrinsic
  double translation_change_m = 0;   ///< |translation of T_reference_current| [m]
  double rotation_change_deg = 0;    ///< angle of T_reference_current [deg]

  RegistrationResult fine;           ///< the dense stage as it ended
  ConsistencyCounts consistency;     ///< at the final pose
  double expected_noise_m = 0;       ///< sigma of a depth difference at the reference's median depth [m]
  double measured_noise_scale = 0;   ///< the current frame's noise in units of the calibration's model
  double translation_sigma_m = 0;    ///< sqrt of the largest eigenvalue of the translation covariance [m]
  double rotation_sigma_deg = 0;     ///< same for the rotation block [deg]
  ConsistencyCounts room_at_identity;  ///< auto mode: the room outside the workspace before any motion
  RecalibrationTimings timings;
};

class Recalibrator {
 public:
  /// Keeps a reference to `reference`, which must outlive the recalibrator, and makes its clouds ready for the
  /// dense stage once (a few milliseconds), so that recalibrate() does not.
  Recalibrator(const ReferenceModel& reference, RecalibrationOptions options = {});

  /// Throws recal::Error when the frame's size differs from the reference calibration.
  RecalibrationResult recalibrate(const Frame& current) const;

  const RecalibrationOptions& options() const { return options_; }

 private:
  const ReferenceModel& reference_;
  RecalibrationOptions options_;
  RegistrationSettings fine_;                      ///< the dense stage's settings for this sensor
  PreparedTarget whole_target_;                    ///< the reference cloud, for a camera that moved
  std::optional<PreparedTarget> workspace_target_; ///< the workspace alone, for a bench that moved
};

}  // namespace recal
