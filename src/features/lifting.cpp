#include "recal/features/lifting.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "recal/core/error.hpp"
#include "stopwatch.hpp"

namespace recal {

void LiftOptions::validate() const {
  if (min_valid < 1 || min_valid > 9) throw Error("lifting: min_valid must be 1..9", ErrorKind::kUsage);
  if (!(max_spread_m > 0) || !std::isfinite(max_spread_m)) {
    throw Error("lifting: max_spread_m must be positive and finite", ErrorKind::kUsage);
  }
}

KeypointLifter::KeypointLifter(const Calibration& calibration, LiftOptions options)
    : KeypointLifter(calibration, options, RayTable()) {}

KeypointLifter::KeypointLifter(const Calibration& calibration, LiftOptions options, RayTable rays)
    : calibration_(calibration), options_(options), rays_(std::move(rays)) {
  calibration_.validate("keypoint lifting");
  options_.validate();
  if (rays_.x().empty()) {
    rays_ = RayTable(calibration_.camera);
  } else if (rays_.intrinsics() != calibration_.camera) {
    throw Error("keypoint lifting: the ray table given is of another camera", ErrorKind::kUsage);
  }
  valid_raw_.resize(65536);
  for (int raw = 0; raw < 65536; ++raw) {
    valid_raw_[static_cast<std::size_t>(raw)] = calibration_.is_valid_depth(static_cast<std::uint16_t>(raw)) ? 1 : 0;
  }
}

LiftStatus KeypointLifter::lift_one(const DepthImage& depth, cv::Point2f pixel, Eigen::Vector3d& point) const {
  if (!std::isfinite(pixel.x) || !std::isfinite(pixel.y) || !calibration_.camera.contains(pixel.x, pixel.y)) {
    return LiftStatus::kOutside;
  }
  const int cu = static_cast<int>(std::lround(pixel.x)), cv_ = static_cast<int>(std::lround(pixel.y));
  std::array<std::uint16_t, 9> values{};
  int count = 0;
  for (int dv = -1; dv <= 1; ++dv) {
    const int v = cv_ + dv;
    if (v < 0 || v >= depth.height) continue;
    for (int du = -1; du <= 1; ++du) {
      const int u = cu + du;
      if (u < 0 || u >= depth.width) continue;
      const std::uint16_t raw = depth.at(u, v);
      if (valid_raw_[raw]) values[static_cast<std::size_t>(count++)] = raw;
    }
  }
  if (count < options_.min_valid) return LiftStatus::kTooFewDepths;
  std::sort(values.begin(), values.begin() + count);
  const double scale = calibration_.depth_scale_m;
  if ((values[static_cast<std::size_t>(count - 1)] - values[0]) * scale > options_.max_spread_m) {
    return LiftStatus::kDiscontinuity;
  }
  // Median of the valid depths; with an even count the mean of the middle two.
  const std::size_t mid = static_cast<std::size_t>(count / 2);
  const double raw_median = count % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
  const double z = raw_median * scale;
  const Eigen::Vector3f ray = options_.subpixel_rays ? rays_.ray_bilinear(pixel.x, pixel.y) : rays_.ray(cu, cv_);
  point = z * ray.cast<double>();
  return LiftStatus::kLifted;
}

LiftedKeypoints KeypointLifter::lift(const DepthImage& depth, const std::vector<cv::Point2f>& pixels) const {
  if (!depth.same_size(calibration_.camera.width, calibration_.camera.height)) {
    throw Error("keypoint lifting: depth image is " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                    ", the calibration " + std::to_string(calibration_.camera.width) + "x" +
                    std::to_string(calibration_.camera.height),
                ErrorKind::kBadInput);
  }
  detail::Stopwatch watch;
  LiftedKeypoints out;
  out.status.resize(pixels.size());
  out.points.reserve(pixels.size());
  out.source_index.reserve(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    Eigen::Vector3d p;
    const LiftStatus status = lift_one(depth, pixels[i], p);
    out.status[i] = status;
    switch (status) {
      case LiftStatus::kLifted:
        out.points.push_back(p);
        out.source_index.push_back(static_cast<int>(i));
        break;
      case LiftStatus::kOutside:
        ++out.outside;
        break;
      case LiftStatus::kTooFewDepths:
        ++out.too_few_depths;
        break;
      case LiftStatus::kDiscontinuity:
        ++out.discontinuities;
        break;
    }
  }
  out.time_ms = watch.lap_ms();
  return out;
}

LiftedKeypoints KeypointLifter::lift(const DepthImage& depth, const std::vector<cv::KeyPoint>& keypoints) const {
  std::vector<cv::Point2f> pixels;
  pixels.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) pixels.push_back(k.pt);
  return lift(depth, pixels);
}

}  // namespace recal
