#include "recal/features/surf.hpp"

#include <chrono>
#include <cmath>

#include "recal/core/error.hpp"
#include "surf_internal.hpp"

namespace recal {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void check_image(const cv::Mat& gray8, const cv::Mat& mask) {
  if (gray8.empty() || gray8.type() != CV_8UC1) {
    throw Error("surf: expected a non-empty 8-bit single-channel image", ErrorKind::kBadInput);
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gray8.size())) {
    throw Error("surf: the mask must be 8-bit single-channel and the image's size", ErrorKind::kBadInput);
  }
}

}  // namespace

void SurfOptions::validate() const {
  if (!std::isfinite(hessian_threshold) || hessian_threshold < 0) {
    throw Error("surf: hessian_threshold must be finite and >= 0", ErrorKind::kUsage);
  }
  if (octaves < 1 || octaves > 6) throw Error("surf: octaves must be 1..6", ErrorKind::kUsage);
  if (layers < 3 || layers > 8) throw Error("surf: layers must be 3..8", ErrorKind::kUsage);
  if (initial_step < 1 || initial_step > 2) throw Error("surf: initial step must be 1 or 2", ErrorKind::kUsage);
  if (max_features < 0) throw Error("surf: max_features must be >= 0", ErrorKind::kUsage);
  if (num_threads < 1) throw Error("surf: num_threads must be >= 1", ErrorKind::kUsage);
}

Surf::Surf(SurfOptions options) : options_(options) { options_.validate(); }

std::vector<cv::KeyPoint> Surf::detect(const cv::Mat& gray8, const cv::Mat& mask) const {
  check_image(gray8, mask);
  const detail::IntegralImage integral(gray8);
  return detail::surf_detect(integral, mask, options_);
}

cv::Mat Surf::describe(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints) const {
  check_image(gray8, cv::Mat());
  const detail::IntegralImage integral(gray8);
  cv::Mat descriptors;
  detail::surf_describe(integral, keypoints, options_, descriptors);
  return descriptors;
}

void Surf::detect_and_describe(const cv::Mat& gray8, const cv::Mat& mask, std::vector<cv::KeyPoint>& keypoints,
                               cv::Mat& descriptors, SurfTimings* timings) const {
  check_image(gray8, mask);
  auto start = std::chrono::steady_clock::now();
  const detail::IntegralImage integral(gray8);
  const double integral_ms = ms_since(start);
  start = std::chrono::steady_clock::now();
  keypoints = detail::surf_detect(integral, mask, options_);
  const double detect_ms = ms_since(start);
  start = std::chrono::steady_clock::now();
  detail::surf_describe(integral, keypoints, options_, descriptors);
  if (timings) *timings = {integral_ms, detect_ms, ms_since(start)};
}

}  // namespace recal
