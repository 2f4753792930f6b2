#pragma once
// The coarse stage of recalibration: the pose of the current frame relative to the reference frame from image
// keypoints lifted to 3D - recal's method, which the study did not have.
//
//   reference (once): image -> keypoints + descriptors -> lifted to 3D (3x3 median depth)
//   current:          the same, then 3D-3D correspondences from descriptor matches (ratio test + mutual check)
//                     or from Lucas-Kanade tracks of the reference keypoints into the current image,
//                     -> RANSAC with the 3-point Umeyama solver (ransac_pose), inlier threshold from the depth noise
//                     model, -> least squares on the inliers with per-correspondence thresholds.
//
// Inlier threshold: for a correspondence at depth z the expected distance between its two lifted points has
// standard deviation sqrt(2) sigma(z), sigma(z)^2 = sigma_z(z)^2 + (z sigma_px / f)^2 with sigma_z the axial noise
// model of the reference's calibration (core/depth_noise.hpp) and sigma_px the keypoint localisation error (lateral, through the focal length f).
// RANSAC uses noise_scale x sqrt(2) sigma at the median depth of the correspondences; the final least squares keeps
// a correspondence when its residual is below noise_scale x sqrt(sigma(z_ref)^2 + sigma(z_cur)^2).
//
// Frames: T_reference_current maps points of the current camera frame into the reference camera frame
// (p_reference = T_reference_current * p_current); it is the camera's motion, and
// T_world_current = T_world_reference * T_reference_current.
// Failure that the data causes (too few keypoints, matches or inliers, degenerate geometry) is a status, never an
// exception; a frame without a usable image or with sizes that disagree with its calibration is recal::Error.
// Thread-safety: a KeypointRegistration is immutable; prepare() and estimate() may run concurrently.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/feature_extractor.hpp"
#include "recal/features/features.hpp"
#include "recal/features/flow.hpp"
#include "recal/features/keypoint_options.hpp"
#include "recal/features/lifting.hpp"
#include "recal/features/matching.hpp"
#include "recal/registration/ransac.hpp"

namespace recal {

/// One frame's keypoints, computed once: the reference is prepared when the calibration is made and reused for
/// every later estimate.
struct KeypointFrame {
  Calibration calibration;
  cv::Mat image8;                       ///< the 8-bit image the keypoints were found in (flow tracks read it)
  Features features;                    ///< the lifted keypoints and their descriptors, row i <-> points[i]
  std::vector<Eigen::Vector3d> points;  ///< camera frame [m]
  int detected = 0;                     ///< keypoints before lifting
  /// What these keypoints tell the detector about a later frame of the same scene (feature_extractor.hpp).
  DetectionHint detection_hint;
  LiftedKeypoints lift_report;          ///< per detected keypoint: lifted or why not
  std::vector<cv::KeyPoint> unlifted;   ///< the detected keypoints that could not be lifted
  FeatureTimings timings;
  double lift_ms = 0;
  /// The lifter of this calibration (its ray table costs milliseconds to build): estimate() reuses it for current
  /// frames whose calibration has the same camera and depth model.
  std::shared_ptr<const KeypointLifter> lifter;
};

struct KeypointCorrespondence {
  int reference_index = 0;  ///< into the reference KeypointFrame's points / features
  int current_index = 0;    ///< into the current frame's lifted keypoints (descriptor matches) or tracks
  Eigen::Vector3d p_reference = Eigen::Vector3d::Zero();  ///< reference camera frame [m]
  Eigen::Vector3d p_current = Eigen::Vector3d::Zero();    ///< current camera frame [m]
  cv::Point2f pixel_reference, pixel_current;
};

struct KeypointRegistrationTimings {
  double tone_map_ms = 0, detect_ms = 0, describe_ms = 0;  ///< current frame (the reference is precomputed)
  double lift_ms = 0;
  double correspond_ms = 0;  ///< descriptor matching or flow tracking
  double ransac_ms = 0;
  double refine_ms = 0;
  double total_ms = 0;
};

struct KeypointRegistrationResult {
  KeypointRegistrationStatus status = KeypointRegistrationStatus::kTooFewKeypoints;
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();  ///< valid when status == kSuccess
  int reference_keypoints = 0;  ///< lifted keypoints of the reference
  int current_keypoints = 0;    ///< lifted keypoints (or lifted tracks) of the current frame
  int matched = 0;              ///< 3D-3D correspondences
  std::vector<KeypointCorrespondence> correspondences;
  std::vector<std::uint32_t> inliers;  ///< indices into correspondences, ascending
  double inlier_rmse_m = 0;
  double inlier_threshold_m = 0;  ///< RANSAC's threshold
  int ransac_iterations = 0;
  KeypointRegistrationTimings timings;

  bool ok() const { return status == KeypointRegistrationStatus::kSuccess; }
  int inlier_count() const { return static_cast<int>(inliers.size()); }
};

class KeypointRegistration {
 public:
  /// Validates the options and builds the extractor; throws recal::Error (kUsage) for bad options.
  explicit KeypointRegistration(KeypointRegistrationOptions options = {});

  /// Keypoints, descriptors and 3D points of one frame. Throws recal::Error (kBadInput) when the frame lacks the
  /// chosen image or its sizes disagree with the calibration.
  KeypointFrame prepare(const Frame& frame, const Calibration& calibration) const;
  /// The same for a frame of the camera `same_camera` was prepared for: reuses its lifter (ray table) when the
  /// calibrations' camera and depth model agree, so that a current frame costs detection and lifting only, and
  /// gives the detector same_camera's detection_hint (the same keypoints, found sooner where the scene is alike).
  KeypointFrame prepare(const Frame& frame, const Calibration& calibration, const KeypointFrame& same_camera) const;

  /// T_reference_current from a prepared reference and a current frame.
  KeypointRegistrationResult estimate(const KeypointFrame& reference, const Frame& current,
                                      const Calibration& current_calibration) const;
  /// Same with a current frame prepared already: descriptor matching only (throws recal::Error, kUsage, when the
  /// options ask for flow tracks, which need the current Frame).
  KeypointRegistrationResult estimate(const KeypointFrame& reference, const KeypointFrame& current) const;

  const KeypointRegistrationOptions& options() const { return options_; }

 private:
  cv::Mat image_of(const Frame& frame, const Calibration& calibration, double& tone_map_ms) const;
  /// `earlier` (may be null): a frame of the same camera prepared before; its lifter is used when it was built for
  /// an equivalent calibration (else a new one is built), and its detection hint.
  KeypointFrame prepare_with(const Frame& frame, const Calibration& calibration, const KeypointFrame* earlier) const;
  std::shared_ptr<const KeypointLifter> lifter_for(const Calibration& calibration,
                                                   const std::shared_ptr<const KeypointLifter>& hint) const;
  KeypointRegistrationResult match_prepared(const KeypointFrame& reference, const KeypointFrame& current) const;
  KeypointRegistrationResult solve(const KeypointFrame& reference, std::vector<KeypointCorrespondence> pairs,
                                   int current_keypoints, KeypointRegistrationTimings timings) const;

  KeypointRegistrationOptions options_;
  std::shared_ptr<const FeatureExtractor> extractor_;
};

}  // namespace recal
