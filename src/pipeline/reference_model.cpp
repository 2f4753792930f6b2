#include "recal/pipeline/reference_model.hpp"

#include <algorithm>
#include <limits>

#include "recal/core/depth_noise_estimate.hpp"
#include "recal/core/error.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/pipeline/point_budget.hpp"

namespace recal {

namespace {

// The raw code that marks a pixel as having no measurement in this calibration.
std::uint16_t invalid_code(const Calibration& calibration) {
  for (std::uint16_t code : calibration.invalid_depth_values) {
    if (!calibration.is_valid_depth(code)) return code;
  }
  if (!calibration.is_valid_depth(0)) return 0;
  throw Error("calibration has no depth code meaning 'no measurement' (invalid_depth_values is empty and 0 is "
              "inside depth_range_m)");
}

// Keeps the lifted keypoints whose reference point lies in the workspace; the keypoints are in pixels of the frame
// read at every `step`-th pixel, the mask in the camera's.
KeypointFrame restrict_to(const KeypointFrame& all, const std::vector<std::uint8_t>& mask, int width, int step) {
  std::vector<int> keep;
  for (std::size_t i = 0; i < all.points.size(); ++i) {
    const cv::Point2f& pt = all.features.keypoints[i].pt;
    const int u = step * static_cast<int>(pt.x + 0.5f), v = step * static_cast<int>(pt.y + 0.5f);
    if (mask[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)]) {
      keep.push_back(static_cast<int>(i));
    }
  }
  KeypointFrame restricted = all;
  restricted.features = all.features.subset(keep);
  restricted.points.clear();
  for (int i : keep) restricted.points.push_back(all.points[static_cast<std::size_t>(i)]);
  return restricted;
}

}  // namespace

KeypointRegistrationOptions default_coarse_keypoints() {
  KeypointRegistrationOptions options;
  options.features = parse_feature_config("fast+brief");
  return options;
}

std::vector<FeatureConfig> coarse_detectors(const ReferenceOptions& options) {
  std::vector<FeatureConfig> detectors = {options.keypoints.features};
  for (FeatureConfig fallback : options.fallback_detectors) {
    fallback.num_threads = options.keypoints.features.num_threads;
    const bool repeated = std::any_of(detectors.begin(), detectors.end(),
                                      [&](const FeatureConfig& d) { return d.spec() == fallback.spec(); });
    if (!repeated) detectors.push_back(fallback);
  }
  return detectors;
}

std::vector<KeypointRegistrationOptions> coarse_keypoint_options(const ReferenceOptions& options,
                                                                 const Calibration& calibration) {
  if (!options.prepare_keypoints) return {};
  ReferenceOptions used = options;
  if (options.detector_from_calibration && calibration.keypoint_detector) {
    const int threads = used.keypoints.features.num_threads;
    used.keypoints.features = parse_feature_config(*calibration.keypoint_detector);
    used.keypoints.features.num_threads = threads;
  }
  std::vector<KeypointRegistrationOptions> out;
  for (const FeatureConfig& detector : coarse_detectors(used)) {
    out.push_back(used.keypoints);
    out.back().features = detector;
  }
  return out;
}

DepthImage median_depth(const std::vector<Frame>& frames, const Calibration& calibration) {
  if (frames.empty()) throw Error("reference: no frames given", ErrorKind::kUsage);
  const int w = calibration.camera.width, h = calibration.camera.height;
  for (const Frame& f : frames) {
    if (!f.depth.same_size(w, h)) {
      throw Error("reference frame " + std::to_string(f.index) + ": depth is " + std::to_string(f.depth.width) + "x" +
                  std::to_string(f.depth.height) + ", calibration says " + std::to_string(w) + "x" +
                  std::to_string(h));
    }
  }
  if (frames.size() == 1) return frames.front().depth;
  const std::uint16_t invalid = invalid_code(calibration);
  DepthImage out(w, h, invalid);
  std::vector<std::uint16_t> values;
  values.reserve(frames.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    values.clear();
    for (const Frame& f : frames) {
      if (calibration.is_valid_depth(f.depth.pixels[i])) values.push_back(f.depth.pixels[i]);
    }
    if (2 * values.size() < frames.size()) continue;
    auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    out.pixels[i] = *middle;
  }
  return out;
}

ReferenceModel::ReferenceModel(const Calibration& calibration, const std::vector<Frame>& frames,
                               const ReferenceOptions& options)
    : calibration_(calibration) {
  calibration_.validate("reference calibration");
  // The patches and the keypoints see the frame as the recalibration reads it (point_budget.hpp).
  const int step = sampling_step(calibration_.camera);
  patch_options_ = sampled_patches(options.patches, step);
  backprojector_ = std::make_shared<const Backprojector>(calibration_);
  depth_ = median_depth(frames, calibration_);

  const Frame& first = frames.front();
  backprojector_->backproject(depth_, cloud_, first.ir ? &*first.ir : nullptr);
  NormalOptions normals = options.normals;
  normals.num_threads = options.num_threads;
  normals.viewpoint = Eigen::Vector3f::Zero();
  estimate_normals(cloud_, normals);

  std::vector<float> depths;
  depths.reserve(cloud_.size());
  for (std::size_t i = 0; i < cloud_.size(); ++i) {
    if (cloud_.valid[i]) depths.push_back(cloud_.points[i].z());
  }
  if (!depths.empty()) {
    auto middle = depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2);
    std::nth_element(depths.begin(), middle, depths.end());
    median_depth_m_ = *middle;
  }
  measured_noise_scale_ = recal::measured_noise_scale(depth_, calibration_);

  workspace_mask_.assign(cloud_.size(), 0);
  if (calibration_.workspace_world) {
    AlignedBox box = *calibration_.workspace_world;
    box.min.array() -= options.workspace_margin_m;
    box.max.array() += options.workspace_margin_m;
    const Eigen::Isometry3d& T_world_camera = calibration_.T_world_camera;
    for (std::size_t i = 0; i < cloud_.size(); ++i) {
      const bool inside = cloud_.valid[i] && box.contains(T_world_camera * cloud_.points[i].cast<double>());
      workspace_mask_[i] = inside;
      workspace_pixels_ += inside;
    }
  }

  patches_ = fit_reference_patches(cloud_, calibration_.depth_noise, patch_options_);
  workspace_patches_ = has_workspace()
                           ? fit_reference_patches(workspace_cloud(), calibration_.depth_noise, patch_options_)
                           : patches_;

  if (first.ir.has_value() + first.color.has_value() > 0) {
    Frame keypoint_frame = first;
    keypoint_frame.depth = depth_;
    keypoint_frame = sampled_frame(keypoint_frame, step);
    const Calibration keypoint_calibration = sampled_calibration(calibration_, step);
    for (const KeypointRegistrationOptions& keypoint_options : coarse_keypoint_options(options, calibration_)) {
      ReferenceKeypoints k;
      k.registration = std::make_shared<const KeypointRegistration>(keypoint_options);
      k.whole_frame =
          std::make_shared<const KeypointFrame>(k.registration->prepare(keypoint_frame, keypoint_calibration));
      k.workspace = has_workspace() ? std::make_shared<const KeypointFrame>(restrict_to(
                                          *k.whole_frame, workspace_mask_, calibration_.camera.width, step))
                                    : k.whole_frame;
      keypoint_detectors_.push_back(std::move(k));
    }
  }
}

PointCloud ReferenceModel::workspace_cloud() const {
  PointCloud out = cloud_;
  if (!has_workspace()) return out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (workspace_mask_[i]) continue;
    out.valid[i] = 0;
    out.points[i].setConstant(nan);
  }
  return out;
}

}  // namespace recal
