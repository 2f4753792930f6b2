// recal's SURF behind the FeatureExtractor interface.

#include "extractors.hpp"
#include "recal/features/surf.hpp"

namespace recal::detail {
namespace {

class SurfExtractor final : public FeatureExtractor {
 public:
  SurfExtractor(const FeatureConfig& config, const SurfOptions& options) : FeatureExtractor(config), surf_(options) {}

  DescriptorKind descriptor_kind() const override { return DescriptorKind::kFloat; }

  Features extract(const cv::Mat& gray8, const cv::Mat& mask, const DetectionHint&) const override {
    check_input(gray8, mask);
    Features features;
    features.kind = DescriptorKind::kFloat;
    SurfTimings timings;
    surf_.detect_and_describe(gray8, mask, features.keypoints, features.descriptors, &timings);
    features.timings.detect_ms = timings.integral_ms + timings.detect_ms;
    features.timings.describe_ms = timings.describe_ms;
    return features;
  }

 private:
  Surf surf_;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_surf_extractor(const FeatureConfig& config) {
  SurfOptions options;
  options.hessian_threshold = config.threshold.value_or(options.hessian_threshold);
  options.octaves = int_param(config, "octaves", options.octaves, 1, 6);
  options.layers = int_param(config, "layers", options.layers, 3, 8);
  options.initial_step = int_param(config, "step", options.initial_step, 1, 2);
  options.extended = flag_param(config, "extended", false);
  options.upright = flag_param(config, "upright", false);
  options.max_features = config.max_features;
  options.num_threads = config.num_threads;
  return std::make_unique<SurfExtractor>(config, options);
}

}  // namespace recal::detail
