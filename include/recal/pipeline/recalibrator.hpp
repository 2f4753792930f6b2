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
//   refine    the pose counted per surface patch (registration/patch_information.hpp): patches whose mean
//             differs from the reference beyond their own noise (moved objects, hands) are left out, and
//             Gauss-Newton steps on the agreeing patches alone finish the pose
//   verdict   (verdict.hpp) accepted only when the fine stage converged, the depth images agree
//             (depth_consistency.hpp), the inliers fit within the sensor noise, and the 95 % bound of the pose's
//             uncertainty at the workspace, counted on the agreeing patches, is within the cell's tolerance in every
//             direction
//
// Frames: T_reference_current maps current camera coordinates into the reference camera frame and is the motion
// of the camera relative to the bench; T_world_current = T_world_reference * T_reference_current in both modes
// (the world frame is attached to the bench).
// Failure the data causes is a rejected result with a reason, never an exception; inconsistent input (a frame
// whose size differs from the calibration) is recal::Error.
// Thread-safety: a Recalibrator is immutable after construction (its lazily prepared stages are built under
// std::call_once); recalibrate() may run from any number of threads at once on one recalibrator. It shares
// ownership of its reference model, which is immutable too, so the model lives as long as the longest user.

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/frame.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/pipeline/point_budget.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/registration/global_registration.hpp"
#include "recal/registration/registration.hpp"

namespace recal {

enum class MotionMode { kAuto, kCameraMoved, kBenchMoved };
std::string to_string(MotionMode mode);
/// "auto", "camera-moved", "bench-moved"; throws recal::Error (kUsage) otherwise.
MotionMode parse_motion_mode(const std::string& name);
/// to_string of every mode, in the order above (a CLI's choices).
std::vector<std::string> motion_mode_names();

/// Where the dense stage started: IR (or colour) keypoints, the user's guess, gravity (roll and pitch), the identity,
/// or the frames' geometry (FPFH + RANSAC, when the search from the identity or gravity found no pose the verdict
/// trusts).
enum class CoarseSource { kKeypoints, kInitialGuess, kGravity, kIdentity, kGeometry };
std::string to_string(CoarseSource source);

/// Limits of the verdict. Every one must hold for a result to be accepted.
struct VerdictThresholds {
  double min_agreement = 0.90;             ///< consistent / (consistent + near misses), depth_consistency.hpp
  double min_tile_agreement = 0.80;        ///< fraction of judged reference tiles that agree
  double min_overlap_fraction = 0.25;      ///< compared points / valid current points
  std::size_t min_compared_points = 3000;  ///< compared points (at the verdict's stride)
  double max_rmse_noise_ratio = 2.0;       ///< inlier RMSE / expected sensor noise at the median depth
  /// The accuracy the cell needs; unset: the calibration's `tolerance`, else PoseTolerance's defaults (1 mm,
  /// 0.05 deg). The 95 % bound of the pose's uncertainty (translation of the workspace's centre, rotation) must be
  /// within it in every direction (`uncertain` otherwise).
  std::optional<PoseTolerance> tolerance;
  /// A direction whose 95 % bound exceeds this many tolerances is one the scene does not pin at all: `degenerate`.
  double unconstrained_factor = 10.0;
  /// Without any one of the surfaces that agree (a box face, a person, the bench top), every direction must stay
  /// pinned to within this many tolerances: a pose that hinges on one surface is as wrong as that surface is (a
  /// person who swayed, an object moved along the one direction only it pins) and is `degenerate`.
  double single_surface_factor = 3.0;
  double max_translation_m = 0.6;          ///< larger motions are outside what recal claims to handle [m]
  double max_rotation_deg = 50.0;          ///< [deg]
  /// Without an independent estimate of the motion (keypoints), the pose comes from the wider basin followed by the
  /// dense stage, and the dense stage alone from the same start and from four displaced restarts are second
  /// searches: when one ends more than twice the tolerance away and would pass the depth checks too, with at least
  /// this share of the pose's consistent depth, two poses explain the frames and neither is trusted (`ambiguous`). On 7-Scenes a
  /// 7 deg motion converged 1.8 cm off from the identity and agreed with the reference as well as the truth.
  double rival_consistent_share = 0.9;
  /// ... and the surfaces that agree at either pose fit the second no worse than this (the robust chi-square of the
  /// patches, registration/patch_information.hpp; 16.8 is the 99 % quantile of a chi-square with 6 degrees of
  /// freedom: a second pose outside the first's 99 % confidence region by the surfaces' own evidence is a search
  /// that stopped short, not a rival).
  double rival_chi_square_increase = 16.8;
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
  kDegenerate,          ///< the scene does not pin down every direction (e.g. only a flat table): a 95 % bound
                        ///< beyond VerdictThresholds::unconstrained_factor tolerances
  kLowOverlap,          ///< too little of the current frame lands on the reference
  kDisagreement,        ///< the posed current frame does not agree with the reference depth
  kHighResidual,        ///< the inliers fit worse than the sensor noise allows
  kUncertain,           ///< pinned, but not to the tolerance in some direction
  kMotionTooLarge,      ///< beyond the range recal claims
  kAmbiguous,           ///< without keypoints, a second search found another pose that explains the frames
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
  /// Accepted with no motion: the estimate moved the workspace's centre and turned by less than the 95 % bounds,
  /// so T_reference_current is the identity and T_world_camera the calibration's as it was.
  bool unchanged = false;
  double translation_change_m = 0;   ///< |translation of T_reference_current| [m]
  double rotation_change_deg = 0;    ///< angle of T_reference_current [deg]

  RegistrationResult fine;           ///< the dense stage as it ended
  ConsistencyCounts consistency;     ///< at the final pose
  double expected_noise_m = 0;       ///< sigma of a depth difference at the reference's median depth [m]
  double measured_noise_scale = 0;   ///< the current frame's noise in units of the calibration's model
  /// The pose's uncertainty counted on the agreeing patches (PoseUncertainty::covariance is the one reported),
  /// translation at the workspace's centre (without a workspace: the centre of the agreeing patches).
  PoseUncertainty uncertainty;
  double translation_sigma_m = 0;    ///< 1 sigma of the workspace's displacement along its weakest direction [m]
  double rotation_sigma_deg = 0;     ///< 1 sigma of the rotation about its weakest axis [deg]
  double translation_bound_m = 0;    ///< 95 % bound of the workspace's displacement (kBound95 x sigma) [m]
  double rotation_bound_deg = 0;     ///< 95 % bound of the rotation [deg]
  Eigen::Vector3d weakest_translation_world = Eigen::Vector3d::UnitX();  ///< its direction, world axes (unit)
  Eigen::Vector3d weakest_rotation_axis_world = Eigen::Vector3d::UnitZ();
  PoseTolerance tolerance;           ///< what the bounds were held against
  std::size_t planar_patches = 0;    ///< reference patches that received current points
  std::size_t agreeing_patches = 0;  ///< of those, the ones that agree with the reference (they carry the pose)
  double systematic_sigma_m = 0;     ///< error a patch's pixels share [m] (patch_information.hpp)
  int refinement_steps = 0;          ///< Gauss-Newton steps on the agreeing patches
  /// The largest 95 % bounds with any one agreeing surface left out, and where that surface is (world frame [m]).
  double without_one_surface_bound_m = 0;
  double without_one_surface_bound_deg = 0;
  Eigen::Vector3d hinge_surface_world = Eigen::Vector3d::Zero();
  /// The wider-basin stage ran (no estimate of the motion: identity or gravity) and how it ended.
  bool wide_stage = false;
  RegistrationStatus wide_status = RegistrationStatus::kTooFewCorrespondences;
  /// How the geometric coarse stage ended, when it ran.
  GlobalRegistrationStatus geometry_status = GlobalRegistrationStatus::kNoConsensus;
  /// The second searches (the dense stage alone from the same start, then from the pose displaced along its weakest
  /// directions) ran; where the strongest rival ended relative to the pose (at the workspace's centre; the search
  /// from the same start when none is a rival) and its consistent depth as a share of the pose's.
  bool second_search = false;
  double second_search_distance_m = 0;
  double second_search_distance_deg = 0;
  double second_search_consistent_share = 0;
  /// How much worse the surfaces fit where it ended than at the pose (chi_square_increase).
  double second_search_chi_square_increase = 0;
  /// Camera moved with a workspace, nothing estimated the motion: where the dense stage on the workspace alone
  /// ended from the pose, and how much better the workspace's patches fit there (chi_square_increase; 0 when it
  /// ended within twice the tolerance).
  double bench_distance_m = 0, bench_distance_deg = 0, bench_chi_square_increase = 0;
  bool second_search_agrees = false;  ///< where it ended is a rival: passes the depth checks, the surfaces fit it
  bool refinement_converged = false;  ///< the last refinement step was below a third of a sigma
  ConsistencyCounts room_at_identity;  ///< auto mode: the room outside the workspace before any motion
  RecalibrationTimings timings;
};

/// The radius holding 95 % of a three-dimensional Gaussian error of standard deviation sigma in every direction:
/// sqrt(chi-square_3 at 0.95) = 2.80. Applied to the weakest direction's sigma it bounds any 3-D error shape.
constexpr double kBound95 = 2.7955;

class Recalibrator {
 public:
  /// Shares ownership of `reference` (a model loaded once can serve several recalibrators and monitors) and makes
  /// its cloud ready for the dense stage once (a few milliseconds), so that recalibrate() does not. Throws
  /// recal::Error (kUsage) for a null model, or for bench-moved mode without a workspace.
  explicit Recalibrator(std::shared_ptr<const ReferenceModel> reference, RecalibrationOptions options = {});
  /// The same with a model of its own: moved in (or copied, a few MB of clouds), so a temporary is safe too:
  /// `Recalibrator r(*load_reference_model(...))` keeps what it needs.
  explicit Recalibrator(ReferenceModel reference, RecalibrationOptions options = {});

  /// Throws recal::Error when the frame's size differs from the reference calibration.
  RecalibrationResult recalibrate(const Frame& current) const;
  /// The verdict on a pose found elsewhere (a survey, a tracker, a simulator's truth), without searching: the depth
  /// comparison and the pose's uncertainty from the surfaces that agree at T_reference_current, in `mode` (auto
  /// counts as camera-moved), judged as recalibrate() judges the pose it finds. Accepted means the frames support
  /// that pose to the tolerance; `degenerate` or `uncertain` that the scene cannot pin it however it was found.
  /// Throws as recalibrate() does.
  RecalibrationResult judge_pose(const Frame& current, const Eigen::Isometry3d& T_reference_current,
                                 MotionMode mode = MotionMode::kCameraMoved) const;

  /// Makes ready now what the stages without a keypoint estimate use and otherwise make on first use: the wider
  /// basin's targets, the workspace's dense-stage target, the reference's geometric descriptors (tens of
  /// milliseconds and a few MB). A monitor calls it once at start, so that the first recalibration after a bump
  /// does not pay for them; a one-shot recalibration whose keypoints find the motion never needs them.
  void prepare_searches() const;

  const RecalibrationOptions& options() const { return options_; }
  const ReferenceModel& reference() const { return *reference_; }
  const std::shared_ptr<const ReferenceModel>& shared_reference() const { return reference_; }

 private:
  class Attempt;  // one recalibrate() call, stage by stage (recalibrator.cpp)

  std::shared_ptr<const ReferenceModel> reference_;  ///< never null
  RecalibrationOptions options_;
  FrameSampling sampling_;                         ///< how current frames are read (point_budget.hpp)
  RegistrationSettings fine_;                      ///< the dense stage's settings for this sensor
  RegistrationSettings coarse_look_;               ///< fine_'s coarse levels alone: where a restart is heading
  PreparedTarget whole_target_;                    ///< the reference cloud, for a camera that moved
  /// The workspace alone, for a bench that moved (and the bench check of a camera that moved without a motion
  /// estimate), prepared on first use like the wide targets: a recalibration whose keypoints found the camera's
  /// motion never needs it. Requires a workspace.
  const PreparedTarget& workspace_target() const;
  mutable std::once_flag workspace_once_;
  mutable std::shared_ptr<const PreparedTarget> workspace_target_;

  /// The wider basin before the dense stage when nothing estimated the motion, and its targets, prepared on first
  /// use (std::call_once: recalibrate() stays safe to call from several threads at once).
  struct WideTargets;
  const WideTargets& wide_targets() const;
  RegistrationSettings wide_;
  mutable std::once_flag wide_once_;
  mutable std::shared_ptr<const WideTargets> wide_targets_;
  /// The reference's descriptors for the geometric coarse stage, prepared on first use in the same way.
  struct ReferenceFeatures;
  const ReferenceFeatures& reference_features() const;
  GlobalRegistrationOptions global_;
  mutable std::once_flag features_once_;
  mutable std::shared_ptr<const ReferenceFeatures> reference_features_;
};

}  // namespace recal
