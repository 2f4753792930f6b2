#pragma once
// The families behind FeatureExtractor, each in its own file; make_feature_extractor() picks one.

#include <memory>

#include "recal/features/feature_extractor.hpp"

namespace recal::detail {

/// sift, orb, brisk, akaze, kaze: OpenCV's features2d, detection and description in one pass.
std::unique_ptr<FeatureExtractor> make_opencv_extractor(const FeatureConfig& config);
/// harris, fast: OpenCV corner detection, described by recal's BRIEF or OpenCV's ORB descriptor.
std::unique_ptr<FeatureExtractor> make_corner_extractor(const FeatureConfig& config);
/// surf: recal's own SURF.
std::unique_ptr<FeatureExtractor> make_surf_extractor(const FeatureConfig& config);

/// A whole number parameter in [low, high]; throws recal::Error (kUsage) naming it otherwise.
int int_param(const FeatureConfig& config, const std::string& key, int fallback, int low, int high);
/// A flag parameter (0 or 1).
bool flag_param(const FeatureConfig& config, const std::string& key, bool fallback);

}  // namespace recal::detail
