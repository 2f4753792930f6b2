#pragma once
// Measuring detectors and descriptors under a known image transformation (a homography H_b_a taking pixels of
// image a to image b), as in Mikolajczyk & Schmid 2005 and Mikolajczyk et al. 2005, point form:
// - repeatability: of the keypoints that lie in the part of the scene both images see, the share found again within
//   a tolerance (one-to-one: each keypoint of b answers at most one of a);
// - matching precision: the share of descriptor matches whose keypoints are within the tolerance of each other
//   after mapping by H.
// Used by the tests, bench/features.cpp and `recal experiment`; tolerance in pixels of image b.

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "recal/features/matching.hpp"

namespace recal {

class FeatureExtractor;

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
/// Adds zero-mean Gaussian noise of `sigma` grey levels to an 8-bit image (seeded; saturating).
cv::Mat add_gaussian_noise(const cv::Mat& gray8, double sigma, std::uint64_t seed);

/// A synthetic change of an image: rotation and scaling about its centre, then noise.
struct ImageDistortion {
  double angle_deg = 0;
  double scale = 1;
  double noise_sigma = 0;  ///< grey levels
};

/// Means over images x distortions of one extractor's behaviour, detecting in the overlap of the two images only.
struct DistortionScore {
  double keypoints = 0;      ///< in the first image
  double repeatability = 0;  ///< Repeatability::rate()
  double precision = 0;      ///< MatchingPrecision::precision()
  double correct = 0;        ///< correct matches
};

/// Warps each image by each distortion, extracts in both, and scores repeatability (within `repeat_tolerance_px`)
/// and descriptor matching (ratio test + mutual check, correct within `match_tolerance_px`).
DistortionScore evaluate_under_distortion(const FeatureExtractor& extractor, const std::vector<cv::Mat>& images,
                                          const std::vector<ImageDistortion>& distortions,
                                          double repeat_tolerance_px = 2.0, double match_tolerance_px = 3.0,
                                          const MatchOptions& matching = {});

}  // namespace recal
