#include "recal/pipeline/recalibrator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "recal/core/depth_noise_estimate.hpp"
#include "recal/core/error.hpp"

namespace recal {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string format(double value, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << value;
  return s.str();
}

// sqrt of the largest eigenvalue of a 3x3 block of the pose covariance.
double block_sigma(const Matrix6d& covariance, int first) {
  const Eigen::Matrix3d block = covariance.block<3, 3>(first, first);
  if (!block.allFinite()) return std::numeric_limits<double>::infinity();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(block, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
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
// same surface (but never less than 4 noise sigmas of this sensor); the Tukey kernel's scale follows the residuals
// (3 robust sigmas, at least one noise sigma) so people and moved objects that pass the gate get no weight.
// Convergence: an update below 0.05 mm and 0.002 deg, far inside the accuracy the verdict asks for.
RegistrationSettings fine_settings(const RecalibrationOptions& options, const Intrinsics& camera, double noise_m) {
  RegistrationSettings s;
  s.method = options.method;
  s.association = options.method == RegistrationMethod::kNdt ? AssociationKind::kKdTree : AssociationKind::kProjective;
  s.target_intrinsics = camera;
  s.kernel = "tukey";
  s.kernel_scale.adaptive = true;
  s.kernel_scale.mad_factor = 3.0;
  s.kernel_scale.min_value = std::max(0.002, noise_m);
  s.criteria.max_iterations = 30;
  s.criteria.translation_epsilon_m = 5e-5;
  s.criteria.rotation_epsilon_deg = 2e-3;
  s.min_correspondences = 500;
  // A direction counts as unconstrained below 3 % of the best-constrained one (the engine's default is 1 %): noisy
  // normals of a bare plane seen from 0.6 m lend its three free directions 2 % each, enough to pass 1 % and accept
  // a slide along the table as "no motion"; work cells with objects measure 4 % and more (bench mode, workspace
  // only) and 5-14 % (whole frame).
  s.degeneracy_threshold = 0.03;
  s.num_threads = options.num_threads;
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

}  // namespace

std::string to_string(MotionMode mode) {
  switch (mode) {
    case MotionMode::kAuto: return "auto";
    case MotionMode::kCameraMoved: return "camera-moved";
    case MotionMode::kBenchMoved: return "bench-moved";
  }
  return "?";
}

MotionMode parse_motion_mode(const std::string& name) {
  if (name == "auto") return MotionMode::kAuto;
  if (name == "camera-moved") return MotionMode::kCameraMoved;
  if (name == "bench-moved") return MotionMode::kBenchMoved;
  throw Error("unknown mode '" + name + "' (auto, camera-moved, bench-moved)", ErrorKind::kUsage);
}

std::string to_string(CoarseSource source) {
  switch (source) {
    case CoarseSource::kKeypoints: return "keypoints";
    case CoarseSource::kInitialGuess: return "initial-guess";
    case CoarseSource::kGravity: return "gravity";
    case CoarseSource::kIdentity: return "identity";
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
  }
  return "?";
}

Recalibrator::Recalibrator(const ReferenceModel& reference, RecalibrationOptions options)
    : reference_(reference),
      options_(std::move(options)),
      fine_(fine_settings(options_, reference.calibration().camera, reference.difference_noise_m())),
      whole_target_(reference.cloud(), fine_) {
  options_.consistency.noise = reference.calibration().depth_noise;
  if (reference.has_workspace()) {
    workspace_target_.emplace(reference.workspace_cloud(), fine_);
  } else if (options_.mode == MotionMode::kBenchMoved) {
    throw Error("bench-moved mode needs the workspace box of the calibration (workspace_world in calibration.json)",
                ErrorKind::kUsage);
  }
}

RecalibrationResult Recalibrator::recalibrate(const Frame& current) const {
  const auto start = Clock::now();
  const Calibration& calibration = reference_.calibration();
  const Intrinsics& camera = calibration.camera;
  RecalibrationResult result;
  auto reject = [&](RejectReason reason, const std::string& explanation) {
    result.accepted = false;
    result.reason = reason;
    result.explanation = explanation;
    result.timings.total_ms = ms_since(start);
    return result;
  };

  // Prepare.
  auto stage = Clock::now();
  PointCloud cloud;
  reference_.backprojector().backproject(current.depth, cloud);
  const std::size_t valid = cloud.count_valid();
  result.measured_noise_scale = measured_noise_scale(current.depth, calibration);
  result.timings.prepare_ms = ms_since(stage);
  const std::size_t min_valid = std::max<std::size_t>(options_.verdict.min_compared_points, cloud.size() / 50);
  if (valid < min_valid) {
    return reject(RejectReason::kTooFewPoints, "the current frame has " + std::to_string(valid) +
                                                   " valid depth pixels, at least " + std::to_string(min_valid) +
                                                   " are needed");
  }

  // Coarse, over the whole frame first (a bench-moved mode asked for uses the workspace's keypoints only).
  stage = Clock::now();
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
  result.coarse_source = CoarseSource::kIdentity;
  // The detectors in order until one gives an estimate. With descriptor matches each detector's current keypoints
  // are found once, whichever reference set they meet.
  const std::vector<ReferenceKeypoints>& detectors = reference_.keypoint_detectors();
  std::vector<std::optional<KeypointFrame>> current_keypoints(detectors.size());
  auto coarse_from_keypoints = [&](bool workspace_only) {  // only when the reference has keypoints
    KeypointRegistrationResult keypoints;
    for (std::size_t d = 0; d < detectors.size() && !keypoints.ok(); ++d) {
      const KeypointRegistration& registration = *detectors[d].registration;
      const KeypointFrame& reference_keypoints =
          workspace_only ? *detectors[d].workspace : *detectors[d].whole_frame;
      if (registration.options().source == CorrespondenceSource::kDescriptorMatches) {
        if (!current_keypoints[d]) {
          current_keypoints[d] = registration.prepare(current, calibration, *detectors[d].whole_frame);
        }
        keypoints = registration.estimate(reference_keypoints, *current_keypoints[d]);
      } else {
        keypoints = registration.estimate(reference_keypoints, current, calibration);
      }
      result.keypoint_detector = registration.options().features.spec();
    }
    result.keypoint_status = keypoints.status;
    result.keypoint_inliers = keypoints.inlier_count();
    if (keypoints.ok()) {
      initial = keypoints.T_reference_current;
      result.coarse_source = CoarseSource::kKeypoints;
    }
    return keypoints;
  };
  KeypointRegistrationResult whole_frame_keypoints;
  std::string whole_frame_detector;
  if (options_.initial_T_reference_current) {
    initial = *options_.initial_T_reference_current;
    result.coarse_source = CoarseSource::kInitialGuess;
  } else {
    if (options_.use_keypoints && reference_.has_keypoints()) {
      whole_frame_keypoints = coarse_from_keypoints(options_.mode == MotionMode::kBenchMoved);
      whole_frame_detector = result.keypoint_detector;
    }
    if (result.coarse_source == CoarseSource::kIdentity && options_.gravity_current) {
      initial = gravity_guess(*options_.gravity_current, calibration.T_world_camera);
      result.coarse_source = CoarseSource::kGravity;
    }
  }
  result.timings.coarse_ms = ms_since(stage);

  // The yardstick of every depth check below: the calibration's noise model, widened where the frames measure
  // noisier (RMS of both frames' factors, each at least 1 and at most max_noise_scale), never narrowed; and only
  // when a coarse estimate confirms the motion. From the identity alone the depth checks are the only evidence
  // against a neighbouring minimum, and a wider yardstick let one through on real Kinect v1 data (7-Scenes
  // 150 -> 153 accepted 13 mm off).
  double widening = 1.0;
  if (result.coarse_source != CoarseSource::kIdentity) {
    const double cap = std::max(1.0, options_.verdict.max_noise_scale);
    const double k_reference = std::clamp(reference_.measured_noise_scale(), 1.0, cap);
    const double k_current = std::clamp(result.measured_noise_scale, 1.0, cap);
    widening = std::sqrt((k_reference * k_reference + k_current * k_current) / 2);
  }
  ConsistencyOptions consistency = options_.consistency;
  consistency.noise = consistency.noise.scaled(widening);
  result.expected_noise_m = widening * reference_.difference_noise_m();

  // Mode. The bench moved (and the room did not) when the room outside the workspace agrees with the reference as
  // it is and, if a motion was estimated, better than it does under that motion: a floor alone agrees with both
  // when the camera slid parallel to it.
  stage = Clock::now();
  result.mode = options_.mode;
  if (result.mode == MotionMode::kAuto) {
    result.mode = MotionMode::kCameraMoved;
    if (reference_.has_workspace()) {
      ConsistencyOptions room = consistency;
      room.stride = 4;
      room.reference_mask = &reference_.workspace_mask();
      room.invert_mask = true;
      result.room_at_identity =
          compare_with_reference(cloud, Eigen::Isometry3d::Identity(), reference_.cloud(), camera, room);
      const ConsistencyCounts& still = result.room_at_identity;
      bool bench_moved = still.compared >= 500 && still.agreement() >= options_.verdict.min_agreement &&
                         still.tile_agreement() >= options_.verdict.min_tile_agreement;
      const bool estimated = result.coarse_source != CoarseSource::kIdentity;
      const bool from_keypoints = result.coarse_source == CoarseSource::kKeypoints;
      auto keep_whole_frame = [&] {  // the whole frame's keypoint estimate as the coarse pose
        initial = whole_frame_keypoints.T_reference_current;
        result.keypoint_status = whole_frame_keypoints.status;
        result.keypoint_inliers = whole_frame_keypoints.inlier_count();
        result.keypoint_detector = whole_frame_detector;
      };
      // The bench's own keypoints (the whole-frame ones may have locked onto the static room); the whole frame's
      // estimate stays when they fail.
      std::optional<KeypointRegistrationResult> bench_keypoints;
      auto from_bench_keypoints = [&] {
        const auto again = Clock::now();
        bench_keypoints = coarse_from_keypoints(true);
        if (!bench_keypoints->ok()) keep_whole_frame();
        result.timings.coarse_ms += ms_since(again);
      };
      if (bench_moved && estimated) {
        const ConsistencyCounts moved = compare_with_reference(cloud, initial, reference_.cloud(), camera, room);
        bench_moved = static_cast<double>(still.consistent) > 1.2 * static_cast<double>(moved.consistent);
        if (!bench_moved && from_keypoints) {
          // The room agrees as it is and under the estimate alike (a room that is mostly floor cannot tell a
          // slide along it). The bench may have slid along its own plane, which leaves a bare top's depth
          // unchanged: its own keypoints decide, moved unless the whole frame's estimate explains them as well.
          // When they give no estimate and the whole frame's keypoints cannot tell the camera from unmoved, the
          // bench is all that can have moved: it is registered on its own, which is right whether or not it did
          // (the calibration is the camera's pose relative to the bench) and rejected as degenerate where its
          // shape cannot tell.
          from_bench_keypoints();
          bench_moved = bench_keypoints->ok()
                            ? !indistinguishable(*bench_keypoints, whole_frame_keypoints.T_reference_current)
                            : indistinguishable(whole_frame_keypoints, Eigen::Isometry3d::Identity());
          if (!bench_moved) keep_whole_frame();
        }
      }
      if (bench_moved) {
        result.mode = MotionMode::kBenchMoved;
        if (from_keypoints && !bench_keypoints) from_bench_keypoints();
      }
    }
  }
  const bool bench = result.mode == MotionMode::kBenchMoved;
  result.T_reference_current_coarse = initial;
  result.timings.mode_ms = ms_since(stage);

  // Fine.
  stage = Clock::now();
  result.fine = register_clouds(cloud, bench ? *workspace_target_ : whole_target_, fine_, initial);
  result.T_reference_current = result.fine.T_target_source;
  result.T_world_camera = calibration.T_world_camera * result.T_reference_current;
  result.translation_change_m = result.T_reference_current.translation().norm();
  result.rotation_change_deg = rad_to_deg(rotation_angle_rad(result.T_reference_current));
  result.timings.fine_ms = ms_since(stage);

  // Verdict.
  stage = Clock::now();
  ConsistencyOptions check = consistency;
  check.stride = 2;
  check.reference_mask = bench ? &reference_.workspace_mask() : nullptr;
  check.invert_mask = false;
  result.consistency = compare_with_reference(cloud, result.T_reference_current, reference_.cloud(), camera, check);
  result.translation_sigma_m = block_sigma(result.fine.covariance, 3);
  result.rotation_sigma_deg = rad_to_deg(block_sigma(result.fine.covariance, 0));
  result.timings.verdict_ms = ms_since(stage);

  const VerdictThresholds& limits = options_.verdict;
  const ConsistencyCounts& c = result.consistency;
  const std::size_t valid_at_stride = std::max<std::size_t>(1, valid / 4);
  const double overlap = static_cast<double>(c.compared) / static_cast<double>(valid_at_stride);
  if (result.fine.status == RegistrationStatus::kDegenerate || result.fine.degeneracy.degenerate_dofs > 0) {
    std::string directions;
    for (const DegenerateDirection& d : result.fine.degeneracy.directions) {
      directions += (directions.empty() ? "" : "; ") + d.description;
    }
    return reject(RejectReason::kDegenerate,
                  "the scene leaves " + std::to_string(result.fine.degeneracy.degenerate_dofs) +
                      " direction(s) unconstrained: " + directions);
  }
  if (!result.fine.ok()) {
    return reject(result.coarse_source == CoarseSource::kIdentity ? RejectReason::kCoarseFailed
                                                                  : RejectReason::kNotConverged,
                  "the dense registration ended with status " + to_string(result.fine.status) + " (" +
                      to_string(result.fine.criterion) + ") starting from " + to_string(result.coarse_source));
  }
  if (c.compared < limits.min_compared_points || overlap < limits.min_overlap_fraction) {
    return reject(RejectReason::kLowOverlap, "only " + std::to_string(c.compared) + " current points (" +
                                                 format(100 * overlap, 1) + "%) land on the reference");
  }
  if (c.agreement() < limits.min_agreement || c.tile_agreement() < limits.min_tile_agreement) {
    return reject(RejectReason::kDisagreement,
                  format(100 * c.agreement(), 1) + "% of the comparable depth and " +
                      format(100 * c.tile_agreement(), 0) + "% of the image tiles agree with the reference (" +
                      std::to_string(c.near_miss) + " near misses); at least " +
                      format(100 * limits.min_agreement, 0) + "% and " + format(100 * limits.min_tile_agreement, 0) +
                      "% are needed");
  }
  if (result.fine.inlier_rmse_m > limits.max_rmse_noise_ratio * result.expected_noise_m) {
    return reject(RejectReason::kHighResidual, "inlier RMSE " + format(1e3 * result.fine.inlier_rmse_m, 2) +
                                                   " mm exceeds " + format(limits.max_rmse_noise_ratio, 1) +
                                                   " x the expected noise " +
                                                   format(1e3 * result.expected_noise_m, 2) +
                                                   " mm (the current depth measures " +
                                                   format(result.measured_noise_scale, 1) +
                                                   " x the calibration's noise model)");
  }
  if (result.translation_sigma_m > limits.max_translation_sigma_m ||
      result.rotation_sigma_deg > limits.max_rotation_sigma_deg) {
    return reject(RejectReason::kUncertain, "pose uncertainty " + format(1e3 * result.translation_sigma_m, 3) +
                                                " mm / " + format(result.rotation_sigma_deg, 4) +
                                                " deg (1 sigma) exceeds the limits");
  }
  if (result.translation_change_m > limits.max_translation_m || result.rotation_change_deg > limits.max_rotation_deg) {
    return reject(RejectReason::kMotionTooLarge, "the estimated motion " + format(result.translation_change_m, 3) +
                                                     " m / " + format(result.rotation_change_deg, 2) +
                                                     " deg is beyond the supported range");
  }
  if (result.coarse_source == CoarseSource::kIdentity &&
      (result.translation_change_m > limits.max_unconfirmed_translation_m ||
       result.rotation_change_deg > limits.max_unconfirmed_rotation_deg)) {
    return reject(RejectReason::kCoarseFailed,
                  "the dense registration moved " + format(result.translation_change_m, 3) + " m / " +
                      format(result.rotation_change_deg, 2) +
                      " deg from the identity and no coarse estimate confirms it");
  }
  result.accepted = true;
  result.reason = RejectReason::kNone;
  result.explanation = format(100 * c.agreement(), 1) + "% of the depth and " +
                       format(100 * c.tile_agreement(), 0) + "% of the tiles agree, inlier RMSE " +
                       format(1e3 * result.fine.inlier_rmse_m, 2) + " mm, uncertainty " +
                       format(1e3 * result.translation_sigma_m, 3) + " mm / " +
                       format(result.rotation_sigma_deg, 4) + " deg";
  result.timings.total_ms = ms_since(start);
  return result;
}

}  // namespace recal
