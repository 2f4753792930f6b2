#pragma once
// The settings and outcomes of the keypoint stage (keypoint_registration.hpp has the method): detector, matching,
// flow tracking, lifting and RANSAC options, and the status an estimate ends with. Free of OpenCV, so the
// pipeline's public headers (ReferenceOptions, RecalibrationResult) compile without an OpenCV include path; the
// headers of the method itself (features.hpp, matching.hpp, flow.hpp, lifting.hpp, keypoint_registration.hpp)
// take and return OpenCV types.
//
// Thread-safety: plain values and free functions, safe to call concurrently.

#include <cstdint>
#include <limits>
#include <string>

#include "recal/features/feature_config.hpp"
#include "recal/registration/ransac.hpp"

namespace recal {

// Descriptor matching (the method: matching.hpp).
enum class MatcherType { kBruteForce, kFlann };

struct MatchOptions {
  MatcherType matcher = MatcherType::kBruteForce;
  /// Lowe's ratio test: keep the best match only if its distance < ratio x the second best. Outside (0, 1): off.
  double ratio = 0.8;
  /// Keep a match only if the query is also the train descriptor's best match in the query set.
  bool mutual = true;
  /// Drop matches with a larger distance (descriptor units); infinity: no limit.
  double max_distance = std::numeric_limits<double>::infinity();
  // FLANN index: LSH for binary (Muja & Lowe's defaults for ORB-like codes), kd-trees for float descriptors.
  int lsh_tables = 12;
  int lsh_key_bits = 20;
  int lsh_multi_probe = 2;
  int kd_trees = 4;
  int flann_checks = 64;  ///< leaves visited per query
  std::uint64_t seed = 1;
  int num_threads = 1;  ///< brute force only (FLANN runs on the calling thread); results do not depend on it

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

// Lucas-Kanade tracking (flow.hpp).
struct FlowOptions {
  int window_px = 15;             ///< side of the LK integration window, odd (21 tracks no better on RGB-D data, 2x slower)
  int pyramid_levels = 3;         ///< levels above the full image (0: no pyramid)
  int max_iterations = 30;
  double epsilon_px = 0.01;       ///< stop when an iteration moves less than this
  double min_eigen = 1e-4;        ///< reject textureless windows (cv::calcOpticalFlowPyrLK's minEigThreshold)
  double max_forward_backward_px = 1.0;  ///< forward-backward error allowed [px]; <= 0 disables the check

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

// Lifting keypoints to 3D (lifting.hpp).
struct LiftOptions {
  int min_valid = 5;           ///< of the 9 depths in the window, 1..9
  double max_spread_m = 0.03;  ///< max - min of the valid depths in the window [m]
  bool subpixel_rays = true;   ///< ray through the sub-pixel position (else through the pixel centre)

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

// The keypoint stage as a whole (keypoint_registration.hpp).
enum class CorrespondenceSource {
  kDescriptorMatches,  ///< detect in both frames, match descriptors
  kFlowTracks,         ///< track the reference keypoints into the current image (no detection in the current)
};

/// Which image of a frame the keypoints come from.
enum class KeypointImage {
  kAuto,   ///< IR when the frame has it, else colour (RGB-D datasets without IR)
  kIr,     ///< IR, tone-mapped to 8 bits
  kColor,  ///< colour as grey (it must be registered to the depth image)
};

/// RansacOptions with the a-contrario significance check enabled (max_false_alarms = 1e-6).
inline RansacOptions significant_ransac() {
  RansacOptions options;
  options.max_false_alarms = 1e-6;
  return options;
}

struct KeypointRegistrationOptions {
  FeatureConfig features;  ///< detector + descriptor + tone map; default ORB, 1000 features
  KeypointImage image = KeypointImage::kAuto;
  CorrespondenceSource source = CorrespondenceSource::kDescriptorMatches;
  MatchOptions matching;
  FlowOptions flow;
  LiftOptions lifting;
  double noise_scale = 3.0;        ///< inlier threshold in standard deviations of the correspondence distance
  double keypoint_sigma_px = 0.5;  ///< keypoint localisation error [px] (0: depth noise only)
  /// RANSAC settings; inlier_threshold_m is replaced by the noise model's and min_inliers by the one below. The
  /// significance check is on (max_false_alarms 1e-6): unrelated frames let a handful of random matches agree.
  RansacOptions ransac = significant_ransac();
  int min_inliers = 8;             ///< fewer: status kTooFewInliers
  int refinement_rounds = 3;       ///< least-squares rounds with per-correspondence thresholds after RANSAC

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

enum class KeypointRegistrationStatus {
  kSuccess,
  kTooFewKeypoints,         ///< fewer lifted keypoints than min_inliers in either frame
  kTooFewCorrespondences,   ///< fewer matches / tracks than min_inliers
  kTooFewInliers,           ///< RANSAC found no pose that enough correspondences agree on
  kDegenerate,              ///< the inliers do not pin down a pose (collinear)
};

std::string to_string(KeypointRegistrationStatus status);
std::string to_string(CorrespondenceSource source);
/// "matches" / "flow"; throws recal::Error (kUsage) otherwise.
CorrespondenceSource correspondence_source_from_string(const std::string& name);

}  // namespace recal
