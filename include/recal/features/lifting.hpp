#pragma once
// Lifting image keypoints to 3D with the depth image, as the study did: the depth of a keypoint is the median of the
// valid depths in the 3x3 window around its pixel, and the point is that depth along the ray through the keypoint.
//
// A keypoint is rejected (with the reason kept) when fewer than `min_valid` of the 9 depths are measurements, or
// when the valid depths spread over more than `max_spread_m` (the window straddles a depth discontinuity: an object
// edge, where the median could land on either surface or on the mixed pixels between them). Sub-pixel keypoints use
// the ray through their exact position, bilinear in the calibration's per-pixel ray table (distortion included).
//
// Frames and units: points in the camera frame [m]; pixels as OpenCV's (centre of the top-left pixel at (0, 0)).
// Thread-safety: a KeypointLifter is immutable after construction; lift() may run concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"
#include "recal/core/ray_table.hpp"
#include "recal/features/keypoint_options.hpp"

namespace recal {

enum class LiftStatus : std::uint8_t {
  kLifted,
  kOutside,        ///< the keypoint is not inside the depth image
  kTooFewDepths,   ///< fewer than min_valid measurements in the window
  kDiscontinuity,  ///< the window's depths spread over more than max_spread_m
};

struct LiftedKeypoints {
  std::vector<Eigen::Vector3d> points;  ///< camera frame [m], one per lifted keypoint
  std::vector<int> source_index;        ///< for each point: the index of its keypoint in the input
  std::vector<LiftStatus> status;       ///< one per input keypoint
  int too_few_depths = 0;
  int discontinuities = 0;
  int outside = 0;
  double time_ms = 0;

  std::size_t size() const { return points.size(); }
};

class KeypointLifter {
 public:
  /// Validates the calibration (throws recal::Error naming the problem) and builds its ray table.
  explicit KeypointLifter(const Calibration& calibration, LiftOptions options = {});
  /// As above with the calibration's ray table computed before; throws recal::Error (kUsage) when it is of
  /// another camera.
  KeypointLifter(const Calibration& calibration, LiftOptions options, RayTable rays);

  /// Lifts every pixel position; `depth` must have the calibration's size (throws recal::Error otherwise).
  LiftedKeypoints lift(const DepthImage& depth, const std::vector<cv::Point2f>& pixels) const;
  LiftedKeypoints lift(const DepthImage& depth, const std::vector<cv::KeyPoint>& keypoints) const;
  /// One position: the status, and `point` [m] when lifted. `depth` is not size-checked here.
  LiftStatus lift_one(const DepthImage& depth, cv::Point2f pixel, Eigen::Vector3d& point) const;

  const Calibration& calibration() const { return calibration_; }
  const RayTable& rays() const { return rays_; }
  const LiftOptions& options() const { return options_; }

 private:
  Calibration calibration_;
  LiftOptions options_;
  RayTable rays_;
  std::vector<std::uint8_t> valid_raw_;  // 65536 entries: is_valid_depth() of every raw value, looked up per pixel
};

}  // namespace recal
