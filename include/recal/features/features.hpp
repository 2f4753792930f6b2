#pragma once
// Keypoints and their descriptors, as every detector in recal returns them.
//
// Keypoints are OpenCV's: pt in pixels (origin at the centre of the top-left pixel, x right, y down), size the
// diameter of the described neighbourhood [px], angle in degrees clockwise from the x axis (-1: not oriented),
// response the detector's strength (units per detector), octave the pyramid level. Own SURF stores the sign of the
// Laplacian (trace of the Hessian) in class_id: +1 for dark blobs on bright ground, -1 for bright blobs.

#include <opencv2/core.hpp>
#include <vector>

namespace recal {

enum class DescriptorKind {
  kNone,    ///< keypoints only
  kBinary,  ///< CV_8U rows, compared by Hamming distance
  kFloat,   ///< CV_32F rows, compared by Euclidean distance
};

/// Wall-clock time of the stages of one extraction [ms].
struct FeatureTimings {
  double tone_map_ms = 0;
  /// Detection; for the methods that detect and describe in one pass (sift, orb, brisk, akaze, kaze) this is the
  /// whole pass and describe_ms stays 0.
  double detect_ms = 0;
  double describe_ms = 0;
  double total_ms() const { return tone_map_ms + detect_ms + describe_ms; }
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  ///< one row per keypoint (empty for kNone)
  DescriptorKind kind = DescriptorKind::kNone;
  FeatureTimings timings;

  std::size_t size() const { return keypoints.size(); }
  bool empty() const { return keypoints.empty(); }
  /// cv::NORM_HAMMING for binary descriptors, cv::NORM_L2 otherwise.
  int norm_type() const { return kind == DescriptorKind::kBinary ? cv::NORM_HAMMING : cv::NORM_L2; }
  /// Pixel positions of the keypoints.
  std::vector<cv::Point2f> points() const;
  /// Keeps the keypoints (and descriptor rows) at `indices`, in that order.
  Features subset(const std::vector<int>& indices) const;
};

/// Keeps the `max_count` strongest keypoints (by response; ties by position, so the order is reproducible) and
/// their descriptor rows. 0 keeps all.
void retain_strongest(Features& features, int max_count);
/// The indices of the `max_count` strongest keypoints, strongest first (ties by position). 0 keeps all.
std::vector<int> strongest_indices(const std::vector<cv::KeyPoint>& keypoints, int max_count);

}  // namespace recal
