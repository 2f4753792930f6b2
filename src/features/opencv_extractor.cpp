// sift, orb, brisk, akaze, kaze from OpenCV 4.6 features2d: one detectAndCompute pass, then the strongest
// max_features (OpenCV's own limit where the method has one).

#include <functional>
#include <mutex>
#include <opencv2/features2d.hpp>

#include "extractors.hpp"
#include "recal/core/error.hpp"
#include "stopwatch.hpp"

namespace recal::detail {
namespace {

// Most OpenCV methods cost nothing to create, so each call makes its own object and extract() may run
// concurrently. BRISK builds its sampling pattern on creation (tens of milliseconds): it is created once and calls
// on one extractor take turns.
class OpenCvExtractor final : public FeatureExtractor {
 public:
  OpenCvExtractor(const FeatureConfig& config, std::function<cv::Ptr<cv::Feature2D>()> create, DescriptorKind kind,
                  bool reuse = false)
      : FeatureExtractor(config), create_(std::move(create)), kind_(kind) {
    cv::Ptr<cv::Feature2D> made = create_();  // a bad parameter fails here, not at the first frame
    if (reuse) shared_ = made;
  }

  DescriptorKind descriptor_kind() const override { return kind_; }

  Features extract(const cv::Mat& gray8, const cv::Mat& mask, const DetectionHint&) const override {
    check_input(gray8, mask);
    Features features;
    features.kind = kind_;
    Stopwatch watch;
    if (shared_) {
      const std::lock_guard<std::mutex> lock(mutex_);
      watch.lap_ms();
      shared_->detectAndCompute(gray8, mask, features.keypoints, features.descriptors);
    } else {
      create_()->detectAndCompute(gray8, mask, features.keypoints, features.descriptors);
    }
    features.timings.detect_ms = watch.lap_ms();
    retain_strongest(features, config_.max_features);
    return features;
  }

 private:
  std::function<cv::Ptr<cv::Feature2D>()> create_;
  DescriptorKind kind_;
  cv::Ptr<cv::Feature2D> shared_;
  mutable std::mutex mutex_;
};

float float_param(const FeatureConfig& config, const std::string& key, double fallback, double low, double high) {
  const double value = config.param(key, fallback);
  if (!(value >= low && value <= high)) {
    throw Error("features: " + config.detector + " parameter '" + key + "' must be in [" + std::to_string(low) + ", " +
                    std::to_string(high) + "]",
                ErrorKind::kUsage);
  }
  return static_cast<float>(value);
}

}  // namespace

std::unique_ptr<FeatureExtractor> make_opencv_extractor(const FeatureConfig& c) {
  const std::string& name = c.detector;
  if (name == "sift") {
    // Lowe 2004: contrast threshold on DoG values of intensities scaled to [0, 1], divided by the layers.
    const int layers = int_param(c, "layers", 3, 1, 10);
    const double threshold = c.threshold.value_or(0.04);
    const double edge = float_param(c, "edge", 10.0, 1.0, 100.0);
    const double sigma = float_param(c, "sigma", 1.6, 0.5, 5.0);
    const int max = c.max_features;
    return std::make_unique<OpenCvExtractor>(
        c, [=] { return cv::SIFT::create(max, layers, threshold, edge, sigma); }, DescriptorKind::kFloat);
  }
  if (name == "orb") {
    // Rublee et al. 2011: FAST threshold in grey levels, Harris (0) or FAST (1) score for ranking.
    const float scale = float_param(c, "scale", 1.2, 1.01, 4.0);
    const int levels = int_param(c, "levels", 8, 1, 16);
    const int edge = int_param(c, "edge", 31, 1, 128);
    const int patch = int_param(c, "patch", 31, 3, 128);
    const int score = int_param(c, "score", 0, 0, 1);
    const int fast_threshold = static_cast<int>(c.threshold.value_or(20.0));
    // ORB needs a positive limit; "no limit" is the number of pixels of a large frame.
    const int max = c.max_features > 0 ? c.max_features : 1 << 22;
    return std::make_unique<OpenCvExtractor>(
        c,
        [=] {
          return cv::ORB::create(max, scale, levels, edge, 0, 2,
                                 score == 0 ? cv::ORB::HARRIS_SCORE : cv::ORB::FAST_SCORE, patch, fast_threshold);
        },
        DescriptorKind::kBinary);
  }
  if (name == "brisk") {
    // Leutenegger et al. 2011: AGAST score threshold in grey levels.
    const int threshold = static_cast<int>(c.threshold.value_or(30.0));
    const int octaves = int_param(c, "octaves", 3, 0, 8);
    const float pattern_scale = float_param(c, "pattern_scale", 1.0, 0.1, 10.0);
    return std::make_unique<OpenCvExtractor>(
        c, [=] { return cv::BRISK::create(threshold, octaves, pattern_scale); }, DescriptorKind::kBinary, true);
  }
  if (name == "akaze") {
    // Alcantarilla et al. 2013: threshold on the determinant of the Hessian in the nonlinear scale space.
    const float threshold = static_cast<float>(c.threshold.value_or(0.001));
    const int octaves = int_param(c, "octaves", 4, 1, 8);
    const int layers = int_param(c, "layers", 4, 1, 8);
    return std::make_unique<OpenCvExtractor>(
        c,
        [=] {
          return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, threshold, octaves, layers, cv::KAZE::DIFF_PM_G2);
        },
        DescriptorKind::kBinary);
  }
  if (name == "kaze") {
    // Alcantarilla et al. 2012: same threshold; 64-D (128-D extended) SURF-like float descriptor.
    const float threshold = static_cast<float>(c.threshold.value_or(0.001));
    const int octaves = int_param(c, "octaves", 4, 1, 8);
    const int layers = int_param(c, "layers", 4, 1, 8);
    const bool extended = flag_param(c, "extended", false);
    const bool upright = flag_param(c, "upright", false);
    return std::make_unique<OpenCvExtractor>(
        c,
        [=] { return cv::KAZE::create(extended, upright, threshold, octaves, layers, cv::KAZE::DIFF_PM_G2); },
        DescriptorKind::kFloat);
  }
  throw Error("features: no OpenCV extractor for '" + name + "'", ErrorKind::kUsage);
}

}  // namespace recal::detail
