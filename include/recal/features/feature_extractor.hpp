#pragma once
// One interface for every keypoint detector + descriptor recal has: OpenCV's Harris (GFTT), FAST, SIFT, ORB, BRISK,
// AKAZE, KAZE and recal's own SURF and BRIEF, chosen by a FeatureConfig (name + parameters).
//
// extract() takes an 8-bit grey image; extract_ir() tone-maps a 16-bit IR image first (the config's tone map, by
// default default_tone_map(detector)). Both report the count (Features::size()) and the time of each stage.
//
// Thread-safety: extract() and extract_ir() are const and may run concurrently on one extractor; each call builds
// its own OpenCV objects, except BRISK (its pattern takes tens of milliseconds to build: concurrent calls on one
// BRISK extractor take turns). OpenCV's methods use OpenCV's thread pool (cv::setNumThreads is the application's choice);
// recal's SURF and BRIEF use FeatureConfig::num_threads and give the same result for any thread count.

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "recal/core/image.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/features.hpp"

namespace recal {

/// What a frame of the same scene, already seen, tells the detector about this one. A detector that keeps the
/// max_features strongest keypoints may look for strong ones first and look again only when too few are found;
/// the keypoints are exactly those found without the hint, only found sooner.
struct DetectionHint {
  /// The response of the weakest of the max_features keypoints kept in that frame; 0: no hint.
  float weakest_kept_response = 0;
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;

  /// Detects keypoints in `gray8` (CV_8UC1) where `mask` (CV_8UC1, same size; empty: everywhere) is non-zero, keeps
  /// the config's max_features strongest, and describes them. Keypoints the descriptor cannot describe (too close
  /// to the border for its patch) are dropped, so keypoints and descriptor rows always correspond.
  /// `hint` changes the time, never the keypoints (FAST uses it; the other detectors ignore it).
  /// Throws recal::Error (kBadInput) for an empty image or a wrong type or mask size.
  virtual Features extract(const cv::Mat& gray8, const cv::Mat& mask = cv::Mat(),
                           const DetectionHint& hint = {}) const = 0;

  /// Tone-maps a CV_16UC1 IR image, then extract(); timings.tone_map_ms is filled.
  Features extract_ir(const cv::Mat& ir16, const cv::Mat& mask = cv::Mat()) const;
  Features extract_ir(const Image<std::uint16_t>& ir) const;

  const FeatureConfig& config() const { return config_; }
  /// What the descriptor rows hold.
  virtual DescriptorKind descriptor_kind() const = 0;

 protected:
  explicit FeatureExtractor(FeatureConfig config) : config_(std::move(config)) {}
  /// Checks extract()'s arguments; throws recal::Error naming the problem.
  static void check_input(const cv::Mat& gray8, const cv::Mat& mask);

  FeatureConfig config_;
};

/// Validates `config` and builds its extractor. Throws recal::Error (kUsage) for a bad configuration.
std::unique_ptr<FeatureExtractor> make_feature_extractor(const FeatureConfig& config);
/// Same, from a spec string ("orb", "fast+brief:bits=512", ...; see feature_config.hpp).
std::unique_ptr<FeatureExtractor> make_feature_extractor(const std::string& spec);

}  // namespace recal
