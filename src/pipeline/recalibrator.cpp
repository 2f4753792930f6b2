#include "recal/pipeline/recalibrator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "recal/core/depth_noise_estimate.hpp"
#include "recal/core/error.hpp"
#include "recal/core/names.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/pipeline/verdict.hpp"

namespace recal {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The rotation that turns the measured down direction of the current camera into the reference camera's, whose
// down is the world's -z seen from the reference camera.
Eigen::Isometry3d gravity_guess(const Eigen::Vector3d& gravity_current, const Eigen::Isometry3d& T_world_reference) {
  const Eigen::Vector3d down_reference = T_world_reference.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(gravity_current.normalized(), down_reference).toRotationMatrix();
  return T;
}

// Whether a keypoint estimate's matches cannot tell pose T from the estimate: over its inliers, T moves the current
// keypoints by less than half RANSAC's inlier threshold from where the estimate puts them (median; the threshold
// is three standard deviations of a match's distance, so half of it is far beyond the estimate's own error).
bool indistinguishable(const KeypointRegistrationResult& keypoints, const Eigen::Isometry3d& T) {
  if (keypoints.inliers.empty()) return true;
  std::vector<double> shifts;
  shifts.reserve(keypoints.inliers.size());
  for (const std::uint32_t k : keypoints.inliers) {
    const Eigen::Vector3d& p = keypoints.correspondences[k].p_current;
    shifts.push_back((T * p - keypoints.T_reference_current * p).norm());
  }
  const auto middle = shifts.begin() + static_cast<std::ptrdiff_t>(shifts.size() / 2);
  std::nth_element(shifts.begin(), middle, shifts.end());
  return *middle < 0.5 * keypoints.inlier_threshold_m;
}

// Dense stage: projective point-to-plane (or the chosen method), coarse to fine. The gates shrink with the pyramid
// so that the first level absorbs a coarse guess that is a few centimetres off and the last one sees only the
// same surface (but never less than 4 noise sigmas of this sensor); the Tukey kernel's scale (at least one noise
// sigma) keeps people and moved objects that pass the gate from weighing.
// Convergence: an update below 0.05 mm and 0.002 deg, far inside the accuracy the verdict asks for.
// What both searches share: the Tukey kernel with an adaptive scale (3 robust sigmas, at least min_scale_m), the
// convergence epsilons and the thread count. Whether the scene pins every direction is the verdict's question,
// asked in millimetres and degrees on the surfaces that agree with the reference (refine_on_patches); a ratio of
// eigenvalues depends on the scene's shape, so the engine's degeneracy threshold is off.
RegistrationSettings robust_settings(const RecalibrationOptions& options, RegistrationMethod method,
                                     double min_scale_m, double translation_epsilon_m, double rotation_epsilon_deg,
                                     std::size_t min_correspondences) {
  RegistrationSettings s;
  s.method = method;
  s.kernel = "tukey";
  s.kernel_scale.adaptive = true;
  s.kernel_scale.mad_factor = 3.0;
  s.kernel_scale.min_value = min_scale_m;
  s.criteria.max_iterations = 30;
  s.criteria.translation_epsilon_m = translation_epsilon_m;
  s.criteria.rotation_epsilon_deg = rotation_epsilon_deg;
  s.min_correspondences = min_correspondences;
  s.degeneracy_threshold = 0.0;
  s.num_threads = options.num_threads;
  return s;
}

RegistrationSettings fine_settings(const RecalibrationOptions& options, const Intrinsics& camera, double noise_m) {
  // At least 100 pairs: the first level of a bench-moved registration sees every 8th pixel of the workspace alone.
  RegistrationSettings s = robust_settings(options, options.method, std::max(0.002, noise_m), 5e-5, 2e-3, 100);
  s.association = options.method == RegistrationMethod::kNdt ? AssociationKind::kKdTree : AssociationKind::kProjective;
  s.target_intrinsics = camera;
  const double final_gate = std::max(0.01, 4 * noise_m);
  s.max_correspondence_distance_m = final_gate;
  // Named fields: ScheduleLevel gains members over time, and positional initialisation would shift silently.
  auto level = [](int target_level, int source_level, double gate_m, int iterations) {
    ScheduleLevel l;
    l.pyramid_level = target_level;
    l.source_pyramid_level = source_level;
    l.max_correspondence_distance_m = gate_m;
    l.max_iterations = iterations;
    return l;
  };
  // The source thinned more than the target: each level fits a sparser set of current points to the finer
  // reference surface (a quarter of the pixels at the last level is still ~50k points, whose noise averages to
  // hundredths of a millimetre), at a quarter to a sixteenth of the cost.
  s.schedule = {level(2, 3, std::max(0.10, 4 * final_gate), 30), level(1, 2, std::max(0.03, 2 * final_gate), 15),
                level(0, 1, final_gate, 10)};
  return s;
}

// The dense stage's levels but the finest: where a search from a displaced start is heading, at about a third of
// the cost (the finest level reads four times the points of the one before it).
RegistrationSettings coarse_levels(RegistrationSettings fine) {
  if (fine.schedule.size() > 1) fine.schedule.pop_back();
  return fine;
}

// The wider basin before the dense stage when nothing estimated the motion (no keypoints, no guess): point-to-plane
// with nearest-neighbour association on voxel-downsampled clouds, 5 then 2.5 cm, gates of 30 and 8 cm. Unlike the
// projective association, whose pairs are the pixels the current points land on, nearest neighbours find the
// surface a few centimetres and degrees away (a bumped camera's view slides over the whole image): on real
// 7-Scenes frames bumped 9-19 cm and 1.5-9.6 deg, multi-scale point-to-plane from the identity converges where the
// projective stage alone does not.
RegistrationSettings wide_settings(const RecalibrationOptions& options, const Intrinsics& camera, double noise_m) {
  RegistrationSettings s = robust_settings(options, RegistrationMethod::kNicp, std::max(0.01, 4 * noise_m), 2e-4, 1e-2, 100);
  // No robust kernel: where planes that slide agree already, a kernel's scale follows them and gives the surfaces
  // that are still centimetres off, the ones that tell the motion, no weight. The gates bound the outliers instead.
  s.kernel.clear();
  s.association = AssociationKind::kKdTree;
  // Current points the reference camera did not see have no partner; paired with the reference's outline within
  // the gates, they drag the start toward the overlap (procedural cell 1007, the rest of a bench pushed 17 cm into
  // view: refused with them, accepted within 1 mm without).
  s.target_intrinsics = camera;
  s.rejection.target_view = true;
  // Every 4th pixel of both frames (a 2.5 cm voxel still holds several of them at 1-2 m), then the voxel grid: the
  // grid's cost is that of the points it is given.
  s.schedule = {ScheduleLevel(2, 0.30, 30, std::nullopt, 0.05), ScheduleLevel(2, 0.08, 20, std::nullopt, 0.025)};
  return s;
}

// The geometric coarse stage: FPFH + RANSAC (registration/global_registration.hpp) on 3 cm voxels of both clouds,
// coarse by design (about a voxel and a few degrees) and refined by the wider basin and the dense stage after it.
GlobalRegistrationOptions global_settings(const RecalibrationOptions& options) {
  GlobalRegistrationOptions g;
  g.voxel_m = 0.03f;
  g.num_threads = options.num_threads;
  return g;
}

}  // namespace

std::string to_string(MotionMode mode) {
  switch (mode) {
    case MotionMode::kAuto: return "auto";
    case MotionMode::kCameraMoved: return "camera-moved";
    case MotionMode::kBenchMoved: return "bench-moved";
  }
  return "?";
}

std::vector<std::string> motion_mode_names() {
  std::vector<std::string> names;
  for (MotionMode m : {MotionMode::kAuto, MotionMode::kCameraMoved, MotionMode::kBenchMoved}) {
    names.push_back(to_string(m));
  }
  return names;
}

MotionMode parse_motion_mode(const std::string& name) {
  for (MotionMode m : {MotionMode::kAuto, MotionMode::kCameraMoved, MotionMode::kBenchMoved}) {
    if (name == to_string(m)) return m;
  }
  throw Error("unknown mode '" + name + "' (" + join_names(motion_mode_names()) + ")", ErrorKind::kUsage);
}

std::string to_string(CoarseSource source) {
  switch (source) {
    case CoarseSource::kKeypoints: return "keypoints";
    case CoarseSource::kInitialGuess: return "initial-guess";
    case CoarseSource::kGravity: return "gravity";
    case CoarseSource::kIdentity: return "identity";
    case CoarseSource::kGeometry: return "geometry";
  }
  return "?";
}

std::string to_string(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone: return "none";
    case RejectReason::kTooFewPoints: return "too_few_points";
    case RejectReason::kCoarseFailed: return "coarse_failed";
    case RejectReason::kNotConverged: return "not_converged";
    case RejectReason::kDegenerate: return "degenerate";
    case RejectReason::kLowOverlap: return "low_overlap";
    case RejectReason::kDisagreement: return "disagreement";
    case RejectReason::kHighResidual: return "high_residual";
    case RejectReason::kUncertain: return "uncertain";
    case RejectReason::kMotionTooLarge: return "motion_too_large";
    case RejectReason::kAmbiguous: return "ambiguous";
  }
  return "?";
}

struct Recalibrator::WideTargets {
  PreparedTarget whole;
  std::optional<PreparedTarget> workspace;
};

struct Recalibrator::ReferenceFeatures {
  FeatureCloud whole;
  std::optional<FeatureCloud> workspace;
};

const Recalibrator::WideTargets& Recalibrator::wide_targets() const {
  std::call_once(wide_once_, [this] {
    auto targets = std::make_shared<WideTargets>(WideTargets{PreparedTarget(reference_->cloud(), wide_), std::nullopt});
    if (reference_->has_workspace()) targets->workspace.emplace(reference_->workspace_cloud(), wide_);
    wide_targets_ = std::move(targets);
  });
  return *wide_targets_;
}

const PreparedTarget& Recalibrator::workspace_target() const {
  std::call_once(workspace_once_, [this] {
    workspace_target_ = std::make_shared<const PreparedTarget>(reference_->workspace_cloud(), fine_);
  });
  return *workspace_target_;
}

const Recalibrator::ReferenceFeatures& Recalibrator::reference_features() const {
  std::call_once(features_once_, [this] {
    auto features = std::make_shared<ReferenceFeatures>(
        ReferenceFeatures{prepare_feature_cloud(reference_->cloud(), Eigen::Vector3f::Zero(), global_), std::nullopt});
    if (reference_->has_workspace()) {
      features->workspace = prepare_feature_cloud(reference_->workspace_cloud(), Eigen::Vector3f::Zero(), global_);
    }
    reference_features_ = std::move(features);
  });
  return *reference_features_;
}

void Recalibrator::prepare_searches() const {
  wide_targets();
  if (reference_->has_workspace()) workspace_target();
  reference_features();
}

namespace {

// A recalibrator without a model would fail at its first call; say so where it is made.
std::shared_ptr<const ReferenceModel> checked_model(std::shared_ptr<const ReferenceModel> reference) {
  if (!reference) throw Error("recalibrator: the reference model is null", ErrorKind::kUsage);
  return reference;
}

// Bench-moved registration runs on the workspace's pixels alone.
void check_mode(const ReferenceModel& reference, MotionMode mode) {
  if (mode == MotionMode::kBenchMoved && !reference.has_workspace()) {
    throw Error("bench-moved mode needs the workspace box of the calibration (workspace_world in calibration.json)",
                ErrorKind::kUsage);
  }
}

}  // namespace

Recalibrator::Recalibrator(std::shared_ptr<const ReferenceModel> reference, RecalibrationOptions options)
    : reference_(checked_model(std::move(reference))),
      options_(std::move(options)),
      sampling_(reference_->backprojector()),
      fine_(sampled_schedule(fine_settings(options_, reference_->calibration().camera, reference_->difference_noise_m()),
                             sampling_.step())),
      coarse_look_(coarse_levels(fine_)),
      whole_target_(reference_->cloud(), fine_),
      wide_(sampled_schedule(
                wide_settings(options_, reference_->calibration().camera, reference_->difference_noise_m()),
                sampling_.step())),
      global_(global_settings(options_)) {
  options_.consistency.noise = reference_->calibration().depth_noise;
  check_mode(*reference_, options_.mode);
}

Recalibrator::Recalibrator(ReferenceModel reference, RecalibrationOptions options)
    : Recalibrator(std::make_shared<const ReferenceModel>(std::move(reference)), std::move(options)) {}

// One recalibrate() call: the stages in order, each reading what the ones before it left in the result.
class Recalibrator::Attempt {
 public:
  Attempt(const Recalibrator& recalibrator, const Frame& current)
      : r_(recalibrator), reference_(*recalibrator.reference_), current_(current), start_(Clock::now()) {}

  RecalibrationResult run() {
    if (!prepare()) return result_;
    coarse();
    set_noise_yardstick();
    choose_mode();
    const RecalibrationResult before_search = result_;
    search_and_judge();
    // The whole frame found the room's pose and the bench alone fits another one clearly better: the bench moved
    // under a camera that sees mostly the room. The calibration is the camera's pose relative to the bench, so the
    // bench alone is registered (bench-moved), from where it fitted best; right whether the bench or the camera
    // moved. Where the bench's own shape cannot tell, the camera-moved refusal stands (and the geometry may help).
    if (bench_fits_better_alone()) {
      const RecalibrationResult camera_moved = result_;
      resume_from(before_search);
      result_.mode = MotionMode::kBenchMoved;
      initial_ = *bench_alone_;
      search_and_judge();
      if (!result_.accepted) resume_from(camera_moved);
    }
    // Nothing estimated the motion and the search from the identity (or gravity) found no pose the verdict
    // trusts: the geometry of both frames alone (FPFH + RANSAC) may still say where the camera went.
    if (!result_.accepted && unestimated() && geometry_may_help()) {
      const auto stage = Clock::now();
      const std::optional<Eigen::Isometry3d> estimate = coarse_from_geometry();
      const double coarse_ms = ms_since(stage);
      if (estimate) {
        resume_from(before_search);
        result_.geometry_status = GlobalRegistrationStatus::kSuccess;
        result_.coarse_source = CoarseSource::kGeometry;
        result_.T_reference_current_coarse = initial_ = *estimate;
        search_and_judge();
      }
      result_.timings.coarse_ms += coarse_ms;
      result_.timings.total_ms = ms_since(start_);
    }
    return result_;
  }

  // The verdict at a pose given from outside: no search, no refinement; the pose is the one judged.
  RecalibrationResult judge_given(const Eigen::Isometry3d& T, MotionMode mode) {
    if (!prepare()) return result_;
    result_.coarse_source = CoarseSource::kInitialGuess;
    result_.T_reference_current_coarse = initial_ = T;
    set_noise_yardstick();
    result_.mode = mode == MotionMode::kBenchMoved ? mode : MotionMode::kCameraMoved;
    result_.fine.status = RegistrationStatus::kConverged;
    result_.refinement_converged = true;
    set_pose(T);
    const PatchAnalysis analysis = compare_and_count(T);
    result_.fine.inlier_rmse_m = result_.consistency.consistent_rmse_m();
    measure_uncertainty(analysis);
    judge();
    return result_;
  }

  // From the coarse pose: the dense stage (after the wider basin where no independent estimate exists), the patch
  // refinement, the second search where the start was not an estimate, the verdict.
  void search_and_judge() {
    better_rival_.reset();
    fine();
    if (result_.fine.status != RegistrationStatus::kTooFewCorrespondences) refine_on_patches();
    // Keypoints are an estimate independent of the depth; the frames' own geometry is not (it shares their
    // repetitions), so after it, as after the identity, a second search from the identity start checks for a rival.
    if (settled(result_.fine.status) && result_.coarse_source != CoarseSource::kKeypoints) {
      search_again();
      if (!bench() && reference_.has_workspace()) follow_the_bench();
    }
    judge();
    if (better_rival_ && !from_rival_) search_from_better_rival();
  }

  // A second search ended where the surfaces fit clearly better than at the pose: the pose was a local minimum
  // that the search from the start fell into. The dense stage is run again from there (once), and that pose is
  // judged on its own; the refusal of the first pose stands unless the verdict accepts it.
  void search_from_better_rival() {
    const RecalibrationResult first = result_;
    const Eigen::Isometry3d first_initial = initial_;
    const std::optional<Eigen::Isometry3d> first_bench_alone = bench_alone_;
    initial_ = *better_rival_;
    from_rival_ = true;
    search_and_judge();
    from_rival_ = false;
    if (!result_.accepted) {
      resume_from(first);
      initial_ = first_initial;
      bench_alone_ = first_bench_alone;
    }
  }

  // Back to `state`, an earlier point of this attempt, keeping the time spent since.
  void resume_from(const RecalibrationResult& state) {
    const RecalibrationTimings spent = result_.timings;
    result_ = state;
    result_.timings = spent;
  }

  // Auto mode chose camera-moved, and the verdict refused because the bench alone fits another pose clearly better.
  bool bench_fits_better_alone() const {
    return r_.options_.mode == MotionMode::kAuto && !bench() && !result_.accepted && bench_alone_ &&
           result_.bench_chi_square_increase > limits().rival_chi_square_increase;
  }

  // A rejection a better start could turn around: not one the frames themselves cause (too few points, a
  // degenerate scene, noise beyond the sensor's), nor two poses that both explain them (a third opinion from the
  // same depth cannot say which: a pegboard's holes repeat every few centimetres). A rival the surfaces fit
  // clearly better that did not hold up either says the searches are lost, not that two poses fit.
  bool geometry_may_help() const {
    const RejectReason reason = result_.reason;
    const bool lost = reason == RejectReason::kAmbiguous &&
                      result_.second_search_chi_square_increase < -limits().rival_chi_square_increase;
    return lost || reason == RejectReason::kCoarseFailed || reason == RejectReason::kNotConverged ||
           reason == RejectReason::kDisagreement || reason == RejectReason::kLowOverlap;
  }

  // Global registration of the current cloud onto the reference's (registration/global_registration.hpp), both
  // seen from their own camera at the origin; the estimate when RANSAC finds a significant consensus.
  std::optional<Eigen::Isometry3d> coarse_from_geometry() {
    const Recalibrator::ReferenceFeatures& features = r_.reference_features();
    const FeatureCloud& reference = bench() ? *features.workspace : features.whole;
    const FeatureCloud current = prepare_feature_cloud(cloud_, Eigen::Vector3f::Zero(), r_.global_);
    const GlobalRegistrationResult global = register_global(current, reference, r_.global_);
    result_.geometry_status = global.status;
    if (!global.success()) return std::nullopt;
    return global.T_target_source;
  }

 private:
  const Calibration& calibration() const { return reference_.calibration(); }
  const Intrinsics& camera() const { return calibration().camera; }
  const VerdictThresholds& limits() const { return r_.options_.verdict; }
  bool bench() const { return result_.mode == MotionMode::kBenchMoved; }

  void reject(RejectReason reason, const std::string& explanation) {
    result_.accepted = false;
    result_.reason = reason;
    result_.explanation = explanation;
    result_.timings.total_ms = ms_since(start_);
  }

  void set_pose(const Eigen::Isometry3d& T_reference_current) {
    result_.T_reference_current = T_reference_current;
    result_.T_world_camera = calibration().T_world_camera * T_reference_current;
    result_.translation_change_m = T_reference_current.translation().norm();
    result_.rotation_change_deg = rad_to_deg(rotation_angle_rad(T_reference_current));
  }

  // Backprojects the current frame as read at the point budget (point_budget.hpp); false (rejected) when it has too
  // little valid depth.
  bool prepare() {
    const auto stage = Clock::now();
    read_ = &r_.sampling_.read(current_, read_storage_);
    r_.sampling_.backprojector().backproject(read_->depth, cloud_);
    valid_ = cloud_.count_valid();
    result_.measured_noise_scale = measured_noise_scale(read_->depth, r_.sampling_.calibration());
    result_.timings.prepare_ms = ms_since(stage);
    const std::size_t min_valid = std::max<std::size_t>(limits().min_compared_points, cloud_.size() / 50);
    if (valid_ >= min_valid) return true;
    reject(RejectReason::kTooFewPoints, "the current frame has " + std::to_string(valid_) +
                                            " valid depth pixels, at least " + std::to_string(min_valid) +
                                            " are needed");
    return false;
  }

  // The detectors in order until one gives an estimate. With descriptor matches each detector's current keypoints
  // are found once, whichever reference set (whole frame or workspace) they meet.
  KeypointRegistrationResult coarse_from_keypoints(bool workspace_only) {
    const std::vector<ReferenceKeypoints>& detectors = reference_.keypoint_detectors();
    current_keypoints_.resize(detectors.size());
    KeypointRegistrationResult keypoints;
    for (std::size_t d = 0; d < detectors.size() && !keypoints.ok(); ++d) {
      const KeypointRegistration& registration = *detectors[d].registration;
      const KeypointFrame& reference_keypoints = workspace_only ? *detectors[d].workspace : *detectors[d].whole_frame;
      if (registration.options().source == CorrespondenceSource::kDescriptorMatches) {
        if (!current_keypoints_[d]) {
          current_keypoints_[d] = registration.prepare(*read_, r_.sampling_.calibration(), *detectors[d].whole_frame);
        }
        keypoints = registration.estimate(reference_keypoints, *current_keypoints_[d]);
      } else {
        keypoints = registration.estimate(reference_keypoints, *read_, r_.sampling_.calibration());
      }
      result_.keypoint_detector = registration.options().features.spec();
    }
    result_.keypoint_status = keypoints.status;
    result_.keypoint_inliers = keypoints.inlier_count();
    if (keypoints.ok()) {
      initial_ = keypoints.T_reference_current;
      result_.coarse_source = CoarseSource::kKeypoints;
    }
    return keypoints;
  }

  // Coarse, over the whole frame first (a bench-moved mode asked for uses the workspace's keypoints only).
  void coarse() {
    const auto stage = Clock::now();
    result_.coarse_source = CoarseSource::kIdentity;
    const RecalibrationOptions& options = r_.options_;
    if (options.initial_T_reference_current) {
      initial_ = *options.initial_T_reference_current;
      result_.coarse_source = CoarseSource::kInitialGuess;
    } else {
      if (options.use_keypoints && reference_.has_keypoints()) {
        whole_frame_keypoints_ = coarse_from_keypoints(options.mode == MotionMode::kBenchMoved);
        whole_frame_detector_ = result_.keypoint_detector;
      }
      if (result_.coarse_source == CoarseSource::kIdentity && options.gravity_current) {
        initial_ = gravity_guess(*options.gravity_current, calibration().T_world_camera);
        result_.coarse_source = CoarseSource::kGravity;
      }
    }
    result_.timings.coarse_ms = ms_since(stage);
  }

  // The yardstick of every depth check below: the calibration's noise model, widened where the frames measure
  // noisier (RMS of both frames' factors, each at least 1 and at most max_noise_scale), never narrowed; and only
  // when a coarse estimate confirms the motion. From the identity alone the depth checks are the only evidence
  // against a neighbouring minimum, and a wider yardstick let one through on real Kinect v1 data (7-Scenes
  // 150 -> 153 accepted 13 mm off).
  void set_noise_yardstick() {
    double widening = 1.0;
    if (result_.coarse_source != CoarseSource::kIdentity) {
      const double cap = std::max(1.0, limits().max_noise_scale);
      const double k_reference = std::clamp(reference_.measured_noise_scale(), 1.0, cap);
      const double k_current = std::clamp(result_.measured_noise_scale, 1.0, cap);
      widening = std::sqrt((k_reference * k_reference + k_current * k_current) / 2);
    }
    consistency_ = r_.options_.consistency;
    consistency_.noise = consistency_.noise.scaled(widening);
    consistency_.tile_size_px *= r_.sampling_.step();  // as many read pixels per tile as at the budget
    result_.expected_noise_m = widening * reference_.difference_noise_m();
  }

  // The whole frame's keypoint estimate as the coarse pose again.
  void keep_whole_frame() {
    initial_ = whole_frame_keypoints_.T_reference_current;
    result_.keypoint_status = whole_frame_keypoints_.status;
    result_.keypoint_inliers = whole_frame_keypoints_.inlier_count();
    result_.keypoint_detector = whole_frame_detector_;
  }

  // The bench's own keypoints (the whole-frame ones may have locked onto the static room); the whole frame's
  // estimate stays when they fail.
  const KeypointRegistrationResult& bench_keypoints() {
    if (!bench_keypoints_) {
      const auto again = Clock::now();
      bench_keypoints_ = coarse_from_keypoints(true);
      if (!bench_keypoints_->ok()) keep_whole_frame();
      result_.timings.coarse_ms += ms_since(again);
    }
    return *bench_keypoints_;
  }

  // Auto mode: the bench moved (and the room did not) when the room outside the workspace agrees with the
  // reference as it is and, if a motion was estimated, better than it does under that motion: a floor alone agrees
  // with both when the camera slid parallel to it.
  bool bench_moved() {
    if (!reference_.has_workspace()) return false;
    ConsistencyOptions room = consistency_;
    room.stride = 4;
    room.reference_mask = &reference_.workspace_mask();
    room.invert_mask = true;
    result_.room_at_identity =
        compare_with_reference(cloud_, Eigen::Isometry3d::Identity(), reference_.cloud(), camera(), room);
    const ConsistencyCounts& still = result_.room_at_identity;
    if (still.compared < 500 || still.agreement() < limits().min_agreement ||
        still.tile_agreement() < limits().min_tile_agreement) {
      return false;
    }
    // Without an estimate of the motion, the room agreeing as it is says the camera stayed only along the
    // directions the room pins: a room that is mostly floor agrees just as well after a slide along it. Unless the
    // room pins every direction, the whole frame is registered (camera-moved), bench and objects included.
    // And when the bench agrees as it is and pins the camera too, nothing moved: the whole frame then pins the
    // pose best (a bench slid along its bare top agrees as it is but pins nothing, and stays bench-moved).
    if (result_.coarse_source == CoarseSource::kIdentity) {
      return pins_at_identity(true) && !pins_at_identity(false);
    }
    const ConsistencyCounts moved = compare_with_reference(cloud_, initial_, reference_.cloud(), camera(), room);
    if (static_cast<double>(still.consistent) > 1.2 * static_cast<double>(moved.consistent)) return true;
    if (result_.coarse_source != CoarseSource::kKeypoints) return false;
    // The room agrees as it is and under the estimate alike (a room that is mostly floor cannot tell a slide along
    // it). The bench may have slid along its own plane, which leaves a bare top's depth unchanged: its own keypoints
    // decide, moved unless the whole frame's estimate explains them as well. When they give no estimate and the
    // whole frame's keypoints cannot tell the camera from unmoved, the bench is all that can have moved: it is
    // registered on its own, which is right whether or not it did (the calibration is the camera's pose relative
    // to the bench) and rejected where its shape cannot tell.
    const KeypointRegistrationResult& on_bench = bench_keypoints();
    const bool slid = on_bench.ok() ? !indistinguishable(on_bench, whole_frame_keypoints_.T_reference_current)
                                    : indistinguishable(whole_frame_keypoints_, Eigen::Isometry3d::Identity());
    if (!slid) keep_whole_frame();
    return slid;
  }

  // Whether the room outside the workspace (or the workspace), as it is, agrees and pins every direction of the
  // camera's pose to within unconstrained_factor tolerances (patch_information.hpp, the same count as the verdict's).
  bool pins_at_identity(bool room) {
    ConsistencyOptions check = consistency_;
    check.stride = 2;
    check.reference_mask = &reference_.workspace_mask();
    check.invert_mask = room;
    check.samples = &samples_;
    const ConsistencyCounts counts =
        compare_with_reference(cloud_, Eigen::Isometry3d::Identity(), reference_.cloud(), camera(), check);
    if (counts.agreement() < limits().min_agreement || counts.tile_agreement() < limits().min_tile_agreement) {
      return false;
    }
    const PatchAnalysis analysis = analyse_patches(room ? reference_.patches() : reference_.workspace_patches(),
                                                   samples_, reference_.patch_options());
    const Eigen::Vector3d point = calibration().T_world_camera.inverse() * calibration().workspace_world->center();
    const PoseUncertainty u = pose_uncertainty(analysis.information, point, std::max(0.1, point.norm()));
    const PoseTolerance tolerance = tolerance_used();
    const double limit = limits().unconstrained_factor;
    return kBound95 * u.translation_sigma_m <= limit * tolerance.translation_m &&
           kBound95 * rad_to_deg(u.rotation_sigma_rad) <= limit * tolerance.rotation_deg;
  }

  void choose_mode() {
    const auto stage = Clock::now();
    result_.mode = r_.options_.mode;
    if (result_.mode == MotionMode::kAuto) {
      const bool from_keypoints = result_.coarse_source == CoarseSource::kKeypoints;
      result_.mode = bench_moved() ? MotionMode::kBenchMoved : MotionMode::kCameraMoved;
      if (bench() && from_keypoints) bench_keypoints();
    }
    result_.T_reference_current_coarse = initial_;
    result_.timings.mode_ms = ms_since(stage);
  }

  // Nothing but the identity or gravity says where the camera went.
  bool unestimated() const {
    return result_.coarse_source == CoarseSource::kIdentity || result_.coarse_source == CoarseSource::kGravity;
  }

  const PreparedTarget& fine_target() const { return bench() ? r_.workspace_target() : r_.whole_target_; }

  void fine() {
    const auto stage = Clock::now();
    if (result_.coarse_source != CoarseSource::kGeometry && !from_rival_) initial_start_ = initial_;
    // identity, gravity, a guess, geometry; a rival's pose is the dense stage's own end already
    if (result_.coarse_source != CoarseSource::kKeypoints && !from_rival_) {
      const Recalibrator::WideTargets& wide = r_.wide_targets();
      const RegistrationResult basin =
          register_clouds(cloud_, bench() ? *wide.workspace : wide.whole, r_.wide_, initial_);
      result_.wide_stage = true;
      result_.wide_status = basin.status;
      if (basin.status == RegistrationStatus::kConverged || basin.status == RegistrationStatus::kMaxIterations) {
        initial_ = basin.T_target_source;
      }
    }
    result_.fine = register_clouds(cloud_, fine_target(), r_.fine_, initial_);
    set_pose(result_.fine.T_target_source);
    result_.timings.fine_ms = ms_since(stage);
  }

  // Second searches, the dense stage alone from other starts: the strongest rival pose they found, if any.
  void search_again() {
    const auto stage = Clock::now();
    result_.second_search = true;
    // From the identity start, then from the pose displaced 3 cm each way along its weakest translation and 1 deg
    // each way about its weakest rotation axis (through the point the bounds are stated at): a scene that repeats
    // (a pegboard's holes) has minima a period apart, and one search alone need not land in any other.
    const Eigen::Isometry3d& pose = result_.T_reference_current;
    const Eigen::Vector3d& c = result_.uncertainty.point;
    std::vector<Eigen::Isometry3d> starts = {initial_start_};
    for (const double sign : {1.0, -1.0}) {
      starts.push_back(Eigen::Translation3d(sign * kRestartShiftM * result_.uncertainty.weakest_translation) * pose);
      starts.push_back(Eigen::Translation3d(c) *
                       Eigen::AngleAxisd(sign * deg_to_rad(kRestartTurnDeg), result_.uncertainty.weakest_rotation_axis) *
                       Eigen::Translation3d(-c) * pose);
    }
    bool first = true;
    for (const Eigen::Isometry3d& from : starts) {
      const Rival rival = search_from(from);
      if (rival.agrees && rival.chi_square_increase < -limits().rival_chi_square_increase) better_rival_ = rival.T;
      // The search from the identity start is reported as it is; a restart only when it is the stronger rival.
      if (first || (rival.agrees && (!result_.second_search_agrees || rival.chi_square_increase <
                                                                           result_.second_search_chi_square_increase))) {
        result_.second_search_distance_m = rival.distance_m;
        result_.second_search_distance_deg = rival.distance_deg;
        result_.second_search_consistent_share = rival.consistent_share;
        result_.second_search_chi_square_increase = rival.chi_square_increase;
        result_.second_search_agrees = rival.agrees;
      }
      first = false;
      if (result_.second_search_agrees) break;  // one rival is enough to refuse
    }
    result_.timings.verdict_ms += ms_since(stage);
  }

  // Camera moved with a workspace and nothing estimated the motion: the dense stage on the workspace alone from the
  // pose, and how much better the bench's own patches fit where it ended.
  void follow_the_bench() {
    const auto stage = Clock::now();
    const RegistrationResult alone =
        register_clouds(cloud_, r_.workspace_target(), r_.fine_, result_.T_reference_current);
    if (settled(alone.status)) {
      const Eigen::Isometry3d difference = alone.T_target_source * result_.T_reference_current.inverse();
      const Eigen::Vector3d& c = result_.uncertainty.point;
      result_.bench_distance_m = (difference * c - c).norm();
      result_.bench_distance_deg = rad_to_deg(rotation_angle_rad(difference));
      const PoseTolerance tolerance = tolerance_used();
      if (result_.bench_distance_m > 2 * tolerance.translation_m ||
          result_.bench_distance_deg > 2 * tolerance.rotation_deg) {
        result_.bench_chi_square_increase = chi_square_increase(
            bench_patches_at(alone.T_target_source), bench_patches_at(result_.T_reference_current),
            reference_.patch_options().agreement_sigmas);
        bench_alone_ = alone.T_target_source;
      }
    }
    result_.timings.verdict_ms += ms_since(stage);
  }

  PatchAnalysis bench_patches_at(const Eigen::Isometry3d& T) const {
    std::vector<PosedSample> samples;
    return compare_at(T, true, samples).patches;
  }

  static constexpr double kRestartShiftM = 0.03;
  static constexpr double kRestartTurnDeg = 1.0;

  struct Rival {
    double distance_m = 0, distance_deg = 0;  // from the pose, at the point the bounds are stated at
    double consistent_share = 0;              // its consistent depth as a share of the pose's
    double chi_square_increase = 0;           // how much worse the surfaces fit it (chi_square_increase)
    bool agrees = false;  // beyond twice the tolerance, passes the depth checks, as much consistent depth, fits as well
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // where the search ended (T_reference_current)
  };

  // The dense stage alone from `start`, and where it ended held against the pose.
  Rival search_from(const Eigen::Isometry3d& start) {
    Rival rival;
    const PoseTolerance tolerance = tolerance_used();
    const Eigen::Vector3d& c = result_.uncertainty.point;
    auto measure = [&](const RegistrationResult& search) {
      const Eigen::Isometry3d difference = search.T_target_source * result_.T_reference_current.inverse();
      rival.distance_m = (difference * c - c).norm();
      rival.distance_deg = rad_to_deg(rotation_angle_rad(difference));
    };
    // Most searches come back. One that the coarse levels alone bring to within half the tolerance of the pose has:
    // the finest level would refine it by a fraction of a millimetre, nowhere near the twice the tolerance at which
    // an end counts as elsewhere (on the 588 generalization runs every decision is the same either way). Only the
    // others run the whole schedule, from the same start.
    const RegistrationResult look = register_clouds(cloud_, fine_target(), r_.coarse_look_, start);
    measure(look);
    if (settled(look.status) && rival.distance_m <= tolerance.translation_m / 2 &&
        rival.distance_deg <= tolerance.rotation_deg / 2) {
      return rival;
    }
    const RegistrationResult again = register_clouds(cloud_, fine_target(), r_.fine_, start);
    measure(again);
    if (!settled(again.status) ||
        (rival.distance_m <= 2 * tolerance.translation_m && rival.distance_deg <= 2 * tolerance.rotation_deg)) {
      return rival;
    }
    rival.T = again.T_target_source;
    std::vector<PosedSample> samples;
    const Comparison at_rival = compare_at(again.T_target_source, false, samples);
    const ConsistencyCounts& there = at_rival.counts;
    rival.consistent_share =
        static_cast<double>(there.consistent) / std::max<double>(1.0, static_cast<double>(result_.consistency.consistent));
    // Pixel counts cannot tell a search that stopped a centimetre along a weakly pinned direction from a second
    // minimum; the patches' means can (a slide of 14 mm along a direction pinned to 0.5 mm costs them about
    // (14 / 0.5)^2).
    rival.chi_square_increase =
        chi_square_increase(pose_patches_, at_rival.patches, reference_.patch_options().agreement_sigmas);
    // A rival only if it would pass the depth checks itself (a search that failed leaves most of the image in
    // near misses even where a large plane still agrees) and the surfaces fit it about as well as the pose.
    rival.agrees = there.agreement() >= limits().min_agreement &&
                   there.tile_agreement() >= limits().min_tile_agreement &&
                   rival.consistent_share >= limits().rival_consistent_share &&
                   rival.chi_square_increase <= limits().rival_chi_square_increase;
    return rival;
  }

  // The verdict's depth comparison at pose T over what the fine stage registered (the whole frame, or the workspace
  // when the bench moved) or over the workspace alone, and the patch analysis of the points it compared (into
  // `samples`).
  struct Comparison {
    ConsistencyCounts counts;
    PatchAnalysis patches;
  };
  Comparison compare_at(const Eigen::Isometry3d& T, bool workspace_only, std::vector<PosedSample>& samples) const {
    const bool workspace = workspace_only || bench();
    ConsistencyOptions check = consistency_;
    check.stride = 2;
    check.reference_mask = workspace ? &reference_.workspace_mask() : nullptr;
    check.invert_mask = false;
    check.samples = &samples;
    Comparison c;
    c.counts = compare_with_reference(cloud_, T, reference_.cloud(), camera(), check);
    c.patches = analyse_patches(workspace ? reference_.workspace_patches() : reference_.patches(), samples,
                                reference_.patch_options());
    return c;
  }

  // The pose's comparison: its counts are the verdict's, its points stay for the refinement.
  PatchAnalysis compare_and_count(const Eigen::Isometry3d& T) {
    Comparison c = compare_at(T, false, samples_);
    result_.consistency = c.counts;
    return std::move(c.patches);
  }

  // Gauss-Newton on the agreeing patches until the step is small against the pose's own uncertainty (a third of a
  // sigma in the Mahalanobis sense, so along a weakly pinned direction the pose moves until it has settled there,
  // not merely until a step is below a fixed length). Each step compares the frame again, so which points land on
  // which patch changes a little and the steps jitter at the level of the pose's own noise: a step within a sigma is
  // the last. A refinement, not a search: a step beyond a centimetre or a degree is not taken.
  void refine_on_patches() {
    const auto stage = Clock::now();
    constexpr int kMaxSteps = 3;
    Eigen::Isometry3d T = result_.T_reference_current;
    PatchAnalysis analysis = compare_and_count(T);
    // The directions pinned to within the tolerance; the others are for the verdict to refuse, not to move along.
    const double pinned_sigma_m = tolerance_used().translation_m / kBound95;
    for (int step = 0;; ++step) {
      const Vector6d xi = analysis.step(pinned_sigma_m);
      const double mahalanobis_sq = xi.dot(analysis.information * xi);
      if (mahalanobis_sq < 1.0 / 9.0) {
        result_.refinement_converged = true;
        break;
      }
      // Within a sigma: the step is taken, and the depth counts of the pose it started from stand (moving by less
      // than the pose's own uncertainty changes them by nothing the verdict could see).
      if (mahalanobis_sq < 1.0 && settled(result_.fine.status)) {
        T = se3_exp(xi) * T;
        ++result_.refinement_steps;
        result_.refinement_converged = true;
        break;
      }
      if (step == kMaxSteps) break;
      if (!settled(result_.fine.status) || xi.tail<3>().norm() > 0.01 || xi.head<3>().norm() > deg_to_rad(1.0)) {
        break;
      }
      T = se3_exp(xi) * T;
      ++result_.refinement_steps;
      analysis = compare_and_count(T);
    }
    set_pose(T);
    measure_uncertainty(analysis);
    pose_patches_ = std::move(analysis);
    result_.timings.verdict_ms += ms_since(stage);
  }

  // The pose's uncertainty from the patches that agree at it (`analysis`), and the bounds without each surface.
  void measure_uncertainty(const PatchAnalysis& analysis) {
    result_.planar_patches = analysis.planar_patches;
    result_.agreeing_patches = analysis.agreeing_patches;
    result_.systematic_sigma_m = analysis.systematic_sigma_m;
    // Translation is what the workspace's centre does (the projector's image on the bench); without a workspace,
    // the centre of the surfaces that carry the pose.
    const Eigen::Vector3d point = calibration().workspace_world
                                      ? Eigen::Vector3d(calibration().T_world_camera.inverse() *
                                                        calibration().workspace_world->center())
                                      : analysis.centroid;
    result_.uncertainty = pose_uncertainty(analysis.information, point, std::max(0.1, point.norm()));
    result_.translation_sigma_m = result_.uncertainty.translation_sigma_m;
    result_.rotation_sigma_deg = rad_to_deg(result_.uncertainty.rotation_sigma_rad);
    result_.translation_bound_m = kBound95 * result_.translation_sigma_m;
    result_.rotation_bound_deg = kBound95 * result_.rotation_sigma_deg;
    const Eigen::Matrix3d R_world_reference = calibration().T_world_camera.linear();
    result_.weakest_translation_world = R_world_reference * result_.uncertainty.weakest_translation;
    result_.weakest_rotation_axis_world = R_world_reference * result_.uncertainty.weakest_rotation_axis;
    leave_each_surface_out(analysis, point);
  }

  // The bounds with each agreeing surface left out in turn; the worst, relative to the tolerance, is kept.
  void leave_each_surface_out(const PatchAnalysis& analysis, const Eigen::Vector3d& point) {
    const PoseTolerance tolerance = tolerance_used();
    double worst = -1;
    for (std::size_t k = 0; k < analysis.surface_information.size(); ++k) {
      const PoseUncertainty without = pose_uncertainty(analysis.information - analysis.surface_information[k], point,
                                                       std::max(0.1, point.norm()));
      const double t = kBound95 * without.translation_sigma_m, r = kBound95 * rad_to_deg(without.rotation_sigma_rad);
      const double ratio = std::max(t / tolerance.translation_m, r / tolerance.rotation_deg);
      if (ratio <= worst) continue;
      worst = ratio;
      result_.without_one_surface_bound_m = t;
      result_.without_one_surface_bound_deg = r;
      result_.hinge_surface_world = calibration().T_world_camera * analysis.surface_centroid[k];
    }
  }

  PoseTolerance tolerance_used() const {
    return limits().tolerance ? *limits().tolerance : calibration().tolerance.value_or(PoseTolerance{});
  }

  // The verdict (verdict.hpp) on the evidence gathered; the calibration stays as it was when the motion is within
  // the pose's own uncertainty.
  void judge() {
    result_.tolerance = tolerance_used();
    // The workspace's pixels as the current frame is read (point_budget.hpp).
    const std::size_t step = static_cast<std::size_t>(r_.sampling_.step());
    const std::size_t landable = bench() ? std::min(valid_, reference_.workspace_pixels() / (step * step)) : valid_;
    const Verdict verdict = recal::judge(result_, limits(), VerdictContext{landable, !unestimated()});
    result_.accepted = verdict.accepted;
    result_.reason = verdict.reason;
    result_.explanation = verdict.explanation;
    result_.unchanged = verdict.unchanged;
    if (verdict.unchanged) set_pose(Eigen::Isometry3d::Identity());
    result_.timings.total_ms = ms_since(start_);
  }

  // Converged, or out of iterations (then the patch refinement decides whether it settled).
  static bool settled(RegistrationStatus status) {
    return status == RegistrationStatus::kConverged || status == RegistrationStatus::kMaxIterations;
  }

  const Recalibrator& r_;
  const ReferenceModel& reference_;
  const Frame& current_;
  Frame read_storage_;              // the current frame read at the point budget, when the step is above 1
  const Frame* read_ = &current_;   // what the stages read: current_ or read_storage_
  const Clock::time_point start_;
  RecalibrationResult result_;
  PointCloud cloud_;
  std::size_t valid_ = 0;
  Eigen::Isometry3d initial_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d initial_start_ = Eigen::Isometry3d::Identity();  // where the first search started
  std::vector<std::optional<KeypointFrame>> current_keypoints_;
  KeypointRegistrationResult whole_frame_keypoints_;
  std::string whole_frame_detector_;
  std::optional<KeypointRegistrationResult> bench_keypoints_;
  ConsistencyOptions consistency_;
  std::vector<PosedSample> samples_;
  PatchAnalysis pose_patches_;  // the patches at the pose, for comparing a rival
  std::optional<Eigen::Isometry3d> bench_alone_;  // where the dense stage on the workspace alone ended
  std::optional<Eigen::Isometry3d> better_rival_;  // a second search's end that fits clearly better than the pose
  bool from_rival_ = false;                         // the dense stage ran again from better_rival_
};

RecalibrationResult Recalibrator::recalibrate(const Frame& current) const { return Attempt(*this, current).run(); }

RecalibrationResult Recalibrator::judge_pose(const Frame& current, const Eigen::Isometry3d& T_reference_current,
                                             MotionMode mode) const {
  check_mode(*reference_, mode);
  return Attempt(*this, current).judge_given(T_reference_current, mode);
}

}  // namespace recal
