#include "recal/features/tone_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"

namespace recal {
namespace {

constexpr int kLevels = 65536;

// The raw value at `percentile` of the histogram's pixels (the smallest value v with at least that share <= v).
std::uint16_t value_at_percentile(const std::vector<std::uint32_t>& histogram, std::uint64_t total, double percentile) {
  const double target = std::clamp(percentile, 0.0, 100.0) / 100.0 * static_cast<double>(total);
  std::uint64_t cumulative = 0;
  for (int v = 0; v < kLevels; ++v) {
    cumulative += histogram[static_cast<std::size_t>(v)];
    if (cumulative > 0 && static_cast<double>(cumulative) >= target) return static_cast<std::uint16_t>(v);
  }
  return static_cast<std::uint16_t>(kLevels - 1);
}

// Inverse of the curve on [0, 1], to place the 255 output level boundaries in the input range.
double curve_inverse(double y, const ToneMapOptions& options) {
  switch (options.curve) {
    case ToneCurve::kLinear:
      return y;
    case ToneCurve::kGamma:
      return std::pow(y, options.gamma);
    case ToneCurve::kLog:
      return (std::pow(1.0 + options.log_gain, y) - 1.0) / options.log_gain;
  }
  return y;
}

// Lookup table raw -> 8-bit: level k is output for inputs whose curve value rounds to k, i.e. from the inverse of
// (k - 0.5) / 255 on. 256 curve evaluations instead of one per pixel or per raw value.
std::vector<std::uint8_t> build_lut(std::uint16_t low, std::uint16_t high, const ToneMapOptions& options) {
  std::vector<std::uint8_t> lut(kLevels, 0);
  const double span = std::max(1.0, static_cast<double>(high) - static_cast<double>(low));
  std::array<double, 256> start{};  // first raw value (as a real number) of each level
  start[0] = -1e300;
  for (int k = 1; k < 256; ++k) start[static_cast<std::size_t>(k)] = low + span * curve_inverse((k - 0.5) / 255.0, options);
  // 0 up to low, 255 from high on; the curve only in between (a few thousand of the 65536 raw values).
  std::fill(lut.begin() + high, lut.end(), std::uint8_t{255});
  int level = 0;
  for (int v = low + 1; v < high; ++v) {
    while (level < 255 && static_cast<double>(v) >= start[static_cast<std::size_t>(level + 1)]) ++level;
    lut[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(level);
  }
  if (options.ignore_zero) lut[0] = 0;
  return lut;
}

}  // namespace

void ToneMapOptions::validate() const {
  if (!(low_percentile >= 0 && low_percentile < high_percentile && high_percentile <= 100)) {
    throw Error("tone map: need 0 <= low_percentile < high_percentile <= 100", ErrorKind::kUsage);
  }
  if (!(gamma > 0) || !std::isfinite(gamma)) throw Error("tone map: gamma must be positive", ErrorKind::kUsage);
  if (!(log_gain > 0) || !std::isfinite(log_gain)) {
    throw Error("tone map: log_gain must be positive", ErrorKind::kUsage);
  }
  if (clahe && (!(clahe_clip_limit > 0) || clahe_tiles < 1)) {
    throw Error("tone map: CLAHE needs clahe_clip_limit > 0 and clahe_tiles >= 1", ErrorKind::kUsage);
  }
}

cv::Mat tone_map(const cv::Mat& ir16, const ToneMapOptions& options, ToneMapRange* range) {
  if (ir16.type() != CV_16UC1) {
    throw Error("tone map: expected a 16-bit single-channel image, got OpenCV type " + std::to_string(ir16.type()),
                ErrorKind::kBadInput);
  }
  options.validate();
  cv::Mat out(ir16.size(), CV_8UC1, cv::Scalar(0));
  if (ir16.empty()) return out;

  std::vector<std::uint32_t> histogram(kLevels, 0);
  for (int v = 0; v < ir16.rows; ++v) {
    const std::uint16_t* row = ir16.ptr<std::uint16_t>(v);
    for (int u = 0; u < ir16.cols; ++u) ++histogram[row[u]];
  }
  if (options.ignore_zero) histogram[0] = 0;
  if (options.ignore_saturated) histogram[kLevels - 1] = 0;
  std::uint64_t total = 0;
  for (int v = 0; v < kLevels; ++v) total += histogram[static_cast<std::size_t>(v)];
  if (total == 0) {
    if (range) *range = {};
    return out;  // no measured pixel: an all-black image, honest and harmless to the detectors
  }
  const std::uint16_t low = value_at_percentile(histogram, total, options.low_percentile);
  const std::uint16_t high = std::max<std::uint16_t>(
      value_at_percentile(histogram, total, options.high_percentile), static_cast<std::uint16_t>(low + 1));
  if (range) *range = {low, high};

  const std::vector<std::uint8_t> lut = build_lut(low, high, options);
  for (int v = 0; v < ir16.rows; ++v) {
    const std::uint16_t* in = ir16.ptr<std::uint16_t>(v);
    std::uint8_t* o = out.ptr<std::uint8_t>(v);
    for (int u = 0; u < ir16.cols; ++u) o[u] = lut[in[u]];
  }
  return equalize_if_requested(out, options);
}

GrayImage tone_map(const Image<std::uint16_t>& ir, const ToneMapOptions& options, ToneMapRange* range) {
  return to_gray_image(tone_map(cv_view(ir), options, range));
}

cv::Mat equalize_if_requested(const cv::Mat& gray8, const ToneMapOptions& options) {
  if (!options.clahe || gray8.empty()) return gray8;
  if (gray8.type() != CV_8UC1) throw Error("tone map: CLAHE needs an 8-bit grey image", ErrorKind::kBadInput);
  cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(options.clahe_clip_limit, cv::Size(options.clahe_tiles, options.clahe_tiles));
  cv::Mat equalized;
  clahe->apply(gray8, equalized);
  return equalized;
}

ToneMapOptions default_tone_map(const std::string& detector) {
  // Percentile + log + CLAHE, clip 4: on the real Azure Kinect IR frame it gave every detector the widest coverage and
  // the most correct matches of the maps tried, and on the simulator's IR the most RANSAC inliers for every detector
  // but ORB and SIFT. ORB takes clip 2: its pixel-wise tests on a 31 px patch suffer from the amplified noise, and it
  // kept more inliers with 2 on the simulator (5 %) and on synthetic IR from real images (docs/FEATURES.md,
  // bench_features --tone-table).
  ToneMapOptions options;  // percentile clipping 1 - 99.5 % without zeros and saturation, log curve
  options.clahe = true;
  options.clahe_clip_limit = detector == "orb" ? 2.0 : 4.0;
  return options;
}

std::string to_string(ToneCurve curve) {
  switch (curve) {
    case ToneCurve::kLinear:
      return "linear";
    case ToneCurve::kLog:
      return "log";
    case ToneCurve::kGamma:
      return "gamma";
  }
  return "gamma";
}

ToneCurve tone_curve_from_string(const std::string& name) {
  if (name == "linear") return ToneCurve::kLinear;
  if (name == "log") return ToneCurve::kLog;
  if (name == "gamma") return ToneCurve::kGamma;
  throw Error("tone map: unknown curve '" + name + "' (linear, log, gamma)", ErrorKind::kUsage);
}

}  // namespace recal
