#pragma once
// Measuring detectors and descriptors under a known image transformation (a homography H_b_a taking pixels of
// image a to image b), as in Mikolajczyk & Schmid 2005 and Mikolajczyk et al. 2005, point form:
// - repeatability: of the keypoints that lie in the part of the scene both images see, the share found again within
//   a tolerance (one-to-one: each keypoint of b answers at most one of a);
// - matching precision: the share of descriptor matches whose keypoints are within the tolerance of each other
//   after mapping by H.
// Used by the tests, bench/features.cpp and `recal experiment`; tolerance in pixels of image b.

#include <opencv2/core.hpp>
#include <vector>

namespace recal {

struct Repeatability {
  int common_a = 0;         ///< keypoints of a that map inside b
  int common_b = 0;         ///< keypoints of b that map (by H^-1) inside a
  int repeated = 0;         ///< one-to-one pairs within the tolerance
  double rate() const { return std::min(common_a, common_b) > 0 ? static_cast<double>(repeated) / std::min(common_a, common_b) : 0.0; }
};

struct MatchingPrecision {
  int matches = 0;
  int correct = 0;  ///< matches whose keypoints agree with H within the tolerance
  double precision() const { return matches > 0 ? static_cast<double>(correct) / matches : 0.0; }
};

Repeatability repeatability(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                            const cv::Matx33d& H_b_a, cv::Size size_a, cv::Size size_b, double tolerance_px = 2.0);

/// `matches`: queryIdx indexes a, trainIdx indexes b.
MatchingPrecision matching_precision(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                     const std::vector<cv::DMatch>& matches, const cv::Matx33d& H_b_a,
                                     double tolerance_px = 3.0);

/// Homography of a rotation by `angle_deg` (clockwise on screen) and a scaling by `scale` about `center` [px].
cv::Matx33d rotation_scale_homography(cv::Point2d center, double angle_deg, double scale);
/// Applies H to a point.
cv::Point2d apply_homography(const cv::Matx33d& H, cv::Point2d p);
/// The pixels of an image of `size_b` that H_b_a maps from inside an image of `size_a`, shrunk by `margin_px`
/// (CV_8UC1, 255 inside): detection masks that keep the black border of a warped image out of an evaluation.
cv::Mat overlap_mask(cv::Size size_a, const cv::Matx33d& H_b_a, cv::Size size_b, int margin_px);
/// cv::warpPerspective of `image` by H_b_a into an image of `size` (bilinear; outside: black).
cv::Mat warp_image(const cv::Mat& image, const cv::Matx33d& H_b_a, cv::Size size);

}  // namespace recal
