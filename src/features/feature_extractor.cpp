#include "recal/features/feature_extractor.hpp"

#include <cmath>

#include "extractors.hpp"
#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/tone_map.hpp"
#include "stopwatch.hpp"

namespace recal {

void FeatureExtractor::check_input(const cv::Mat& gray8, const cv::Mat& mask) {
  if (gray8.empty()) throw Error("features: the image is empty", ErrorKind::kBadInput);
  if (gray8.type() != CV_8UC1) {
    throw Error("features: expected an 8-bit single-channel image, got OpenCV type " + std::to_string(gray8.type()),
                ErrorKind::kBadInput);
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gray8.size())) {
    throw Error("features: the mask must be 8-bit single-channel and the image's size", ErrorKind::kBadInput);
  }
}

Features FeatureExtractor::extract_ir(const cv::Mat& ir16, const cv::Mat& mask) const {
  detail::Stopwatch watch;
  const cv::Mat gray8 = tone_map(ir16, config_.effective_tone_map());
  const double tone_ms = watch.lap_ms();
  Features features = extract(gray8, mask);
  features.timings.tone_map_ms = tone_ms;
  return features;
}

Features FeatureExtractor::extract_ir(const Image<std::uint16_t>& ir) const { return extract_ir(cv_view(ir)); }

std::unique_ptr<FeatureExtractor> make_feature_extractor(const FeatureConfig& config) {
  config.validate();
  if (config.detector == "harris" || config.detector == "fast") return detail::make_corner_extractor(config);
  if (config.detector == "surf") return detail::make_surf_extractor(config);
  return detail::make_opencv_extractor(config);
}

std::unique_ptr<FeatureExtractor> make_feature_extractor(const std::string& spec) {
  return make_feature_extractor(parse_feature_config(spec));
}

namespace detail {

int int_param(const FeatureConfig& config, const std::string& key, int fallback, int low, int high) {
  const double value = config.param(key, fallback);
  if (value != std::floor(value) || value < low || value > high) {
    throw Error("features: " + config.detector + " parameter '" + key + "' must be a whole number in [" +
                    std::to_string(low) + ", " + std::to_string(high) + "]",
                ErrorKind::kUsage);
  }
  return static_cast<int>(value);
}

bool flag_param(const FeatureConfig& config, const std::string& key, bool fallback) {
  return int_param(config, key, fallback ? 1 : 0, 0, 1) != 0;
}

}  // namespace detail
}  // namespace recal
