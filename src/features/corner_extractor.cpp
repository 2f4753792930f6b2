// Corner detectors without a descriptor of their own - Harris (Harris & Stephens 1988, through OpenCV's
// goodFeaturesToTrack with the Harris measure) and FAST (Rosten & Drummond 2006, with non-maximum suppression) -
// paired with recal's BRIEF or OpenCV's (rotated BRIEF) ORB descriptor.

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "extractors.hpp"
#include "recal/core/error.hpp"
#include "recal/features/brief.hpp"
#include "recal/features/orientation.hpp"
#include "stopwatch.hpp"

namespace recal::detail {
namespace {

struct CornerSettings {
  bool harris = true;
  // Harris
  double quality = 0.01;  // fraction of the strongest corner's Harris response
  double min_distance = 5;
  int block = 3;
  double k = 0.04;
  bool subpixel = true;
  // FAST
  int fast_threshold = 20;
  bool nms = true;
  cv::FastFeatureDetector::DetectorType fast_type = cv::FastFeatureDetector::TYPE_9_16;
};

class CornerExtractor final : public FeatureExtractor {
 public:
  CornerExtractor(const FeatureConfig& config, CornerSettings settings)
      : FeatureExtractor(config), settings_(settings) {
    if (config.effective_descriptor() == "brief") {
      BriefOptions brief;
      brief.bits = int_param(config, "bits", brief.bits, 128, 512);
      brief.patch_size = int_param(config, "patch", brief.patch_size, 16, 96);
      brief.kernel_sigma = config.param("kernel_sigma", brief.kernel_sigma);
      brief.oriented = flag_param(config, "oriented", false);
      brief.seed = static_cast<std::uint64_t>(int_param(config, "seed", static_cast<int>(brief.seed), 0, 0x7fffffff));
      brief.num_threads = config.num_threads;
      brief_ = Brief(brief);
      use_brief_ = true;
      border_ = brief_.border();
    } else {
      orb_patch_ = int_param(config, "patch", 31, 7, 128);
      // ORB skips keypoints within its edge threshold (here the patch size) of the border; a rotated patch of
      // side p reaches p / sqrt(2) from its centre.
      border_ = orb_patch_;
    }
  }

  DescriptorKind descriptor_kind() const override { return DescriptorKind::kBinary; }

  Features extract(const cv::Mat& gray8, const cv::Mat& mask, const DetectionHint& hint) const override {
    check_input(gray8, mask);
    Features features;
    features.kind = DescriptorKind::kBinary;
    Stopwatch watch;
    features.keypoints = detect(gray8, mask, hint);
    features.timings.detect_ms = watch.lap_ms();
    if (use_brief_) {
      if (brief_.options().oriented) assign_intensity_centroid_orientation(gray8, features.keypoints, border_ / 2);
      features.descriptors = brief_.describe(gray8, features.keypoints);
    } else {
      // ORB's descriptor steers its pattern by the intensity-centroid angle (Rublee et al. 2011, sec. 3.2).
      assign_intensity_centroid_orientation(gray8, features.keypoints, orb_patch_ / 2);
      const cv::Ptr<cv::ORB> orb =
          cv::ORB::create(static_cast<int>(features.keypoints.size()) + 1, 1.2f, 1, orb_patch_, 0, 2,
                          cv::ORB::HARRIS_SCORE, orb_patch_, 20);
      orb->compute(gray8, features.keypoints, features.descriptors);
    }
    features.timings.describe_ms = watch.lap_ms();
    return features;
  }

 private:
  // Corners at least border_ from the image edge (so the descriptor keeps them all), strongest first.
  std::vector<cv::KeyPoint> detect(const cv::Mat& gray8, const cv::Mat& mask, const DetectionHint& hint) const {
    std::vector<cv::KeyPoint> keypoints;
    const cv::Rect inner(border_, border_, gray8.cols - 2 * border_, gray8.rows - 2 * border_);
    if (inner.width <= 0 || inner.height <= 0) return keypoints;
    if (settings_.harris) {
      cv::Mat allowed(gray8.size(), CV_8UC1, cv::Scalar(0));
      allowed(inner).setTo(255);
      if (!mask.empty()) cv::bitwise_and(allowed, mask, allowed);
      std::vector<cv::Point2f> corners;
      std::vector<float> quality;
      cv::goodFeaturesToTrack(gray8, corners, config_.max_features, settings_.quality, settings_.min_distance, allowed,
                              quality, settings_.block, 3, true, settings_.k);
      if (settings_.subpixel && !corners.empty()) {
        // Gradient-orthogonality refinement (Foerstner 1987) to a fraction of a pixel; lifting to 3D uses it.
        cv::cornerSubPix(gray8, corners, cv::Size(2, 2), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
      }
      for (std::size_t i = 0; i < corners.size(); ++i) {
        keypoints.emplace_back(corners[i], 7.0f, -1.0f, quality[i]);
      }
      return keypoints;  // goodFeaturesToTrack returns the strongest first, already limited
    }
    // FAST's response is the largest threshold at which the pixel is still a corner, and a corner found at a higher
    // threshold survives non-maximum suppression exactly when it does at the lower one (a neighbour that could
    // suppress it responds more strongly, so it is found too): a pass at threshold t finds precisely the corners
    // of response >= t. FAST's time grows with the corners it finds (simulated IR frame: 0.7 ms at 20, 0.3 ms at
    // 50), so when a frame of the same scene kept its strongest down to response r, a pass at half of r comes
    // first; it gives the full pass's strongest max_features whenever it finds that many.
    const int hinted = static_cast<int>(0.5f * hint.weakest_kept_response);
    if (settings_.nms && config_.max_features > 0 && hinted > settings_.fast_threshold) {
      keypoints = fast_corners(gray8, mask, hinted);
      if (keypoints.size() < static_cast<std::size_t>(config_.max_features)) keypoints.clear();
    }
    if (keypoints.empty()) keypoints = fast_corners(gray8, mask, settings_.fast_threshold);
    const std::vector<int> order = strongest_indices(keypoints, config_.max_features);
    std::vector<cv::KeyPoint> kept;
    kept.reserve(order.size());
    for (int i : order) kept.push_back(keypoints[static_cast<std::size_t>(i)]);
    return kept;
  }

  // FAST corners at `threshold`, at least border_ from the image edge.
  std::vector<cv::KeyPoint> fast_corners(const cv::Mat& gray8, const cv::Mat& mask, int threshold) const {
    std::vector<cv::KeyPoint> keypoints;
    cv::FastFeatureDetector::create(threshold, settings_.nms, settings_.fast_type)->detect(gray8, keypoints, mask);
    cv::KeyPointsFilter::runByImageBorder(keypoints, gray8.size(), border_);
    return keypoints;
  }

  CornerSettings settings_;
  bool use_brief_ = false;
  Brief brief_;
  int orb_patch_ = 31;
  int border_ = 0;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_corner_extractor(const FeatureConfig& config) {
  CornerSettings s;
  s.harris = config.detector == "harris";
  if (s.harris) {
    s.quality = config.threshold.value_or(0.01);
    if (!(s.quality > 0 && s.quality < 1)) throw Error("features: harris threshold (quality) must be in (0, 1)", ErrorKind::kUsage);
    s.min_distance = config.param("min_distance", 5.0);
    if (!(s.min_distance >= 0)) throw Error("features: harris min_distance must be >= 0", ErrorKind::kUsage);
    s.block = int_param(config, "block", 3, 2, 31);
    s.k = config.param("k", 0.04);
    if (!(s.k > 0 && s.k < 0.25)) throw Error("features: harris k must be in (0, 0.25)", ErrorKind::kUsage);
    s.subpixel = flag_param(config, "subpixel", true);
  } else {
    s.fast_threshold = static_cast<int>(config.threshold.value_or(20.0));
    if (s.fast_threshold < 1 || s.fast_threshold > 254) {
      throw Error("features: fast threshold must be 1..254 grey levels", ErrorKind::kUsage);
    }
    s.nms = flag_param(config, "nms", true);
    const int type = int_param(config, "type", 9, 5, 9);
    if (type == 9) s.fast_type = cv::FastFeatureDetector::TYPE_9_16;
    else if (type == 7) s.fast_type = cv::FastFeatureDetector::TYPE_7_12;
    else if (type == 5) s.fast_type = cv::FastFeatureDetector::TYPE_5_8;
    else throw Error("features: fast type must be 5, 7 or 9 (contiguous pixels on the circle)", ErrorKind::kUsage);
  }
  return std::make_unique<CornerExtractor>(config, s);
}

}  // namespace recal::detail
