#pragma once
// 16-bit infrared -> 8-bit images that keypoint detectors can use.
//
// Kinect-class IR amplitude spans several decades: active illumination falls off with the square of the distance,
// retro-reflectors saturate, dark materials sit near the noise floor. A fixed linear scaling (value / 256) leaves
// most of the frame black. The tone map here is three steps, each optional:
//   1. percentile clipping: [low, high] percentiles of the measured pixels map to [0, 1], the rest is clipped, so a
//      few hot pixels do not compress the range of the whole scene;
//   2. a curve on [0, 1]: linear, log  y = log(1 + g x) / log(1 + g),  or gamma  y = x^(1 / gamma);
//   3. CLAHE (Zuiderveld 1994, cv::CLAHE): contrast-limited adaptive histogram equalisation per tile, which evens
//      out the illumination falloff at the cost of amplifying noise in dark tiles.
// default_tone_map() gives the choice per detector (docs/FEATURES.md shows why).
//
// Thread-safety: free functions, safe to call concurrently.

#include <opencv2/core.hpp>
#include <string>

#include "recal/core/image.hpp"

namespace recal {

enum class ToneCurve { kLinear, kLog, kGamma };

struct ToneMapOptions {
  double low_percentile = 1.0;    ///< [%] of the measured pixels mapped to 0
  double high_percentile = 99.5;  ///< [%] mapped to 1 (255)
  bool ignore_zero = true;        ///< 0 means "no return" on ToF sensors: left out of the percentiles, stays 0
  /// 65535 is saturation (retro-reflectors, specular spots): left out of the percentiles, maps to 255. Real Azure
  /// Kinect frames have a few percent of saturated pixels, enough to drag the high percentile onto them.
  bool ignore_saturated = true;
  ToneCurve curve = ToneCurve::kLog;
  double gamma = 2.2;             ///< y = x^(1/gamma), > 0
  double log_gain = 100.0;        ///< y = log(1 + g x) / log(1 + g), > 0
  bool clahe = false;
  double clahe_clip_limit = 4.0;  ///< cv::CLAHE clip limit (histogram bins are clipped at this multiple of the mean)
  int clahe_tiles = 8;            ///< tiles per image side

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

/// Where percentile clipping put the range: raw values [low, high] map to [0, 255].
struct ToneMapRange {
  std::uint16_t low = 0;
  std::uint16_t high = 0;
};

/// Maps a CV_16UC1 image to CV_8UC1. `range` (optional) receives the clipping range. Throws for another type.
cv::Mat tone_map(const cv::Mat& ir16, const ToneMapOptions& options, ToneMapRange* range = nullptr);
GrayImage tone_map(const Image<std::uint16_t>& ir, const ToneMapOptions& options, ToneMapRange* range = nullptr);

/// Applies only the CLAHE step of `options` (when enabled) to an 8-bit image, for colour/grey input.
cv::Mat equalize_if_requested(const cv::Mat& gray8, const ToneMapOptions& options);

/// The tone map recal uses for `detector` (a name as in FeatureConfig::detector): percentile clipping, the log curve
/// and CLAHE with clip limit 4 (2 for orb). On a real Azure Kinect IR frame (a near object 30x brighter than the room)
/// CLAHE is what lets the absolute thresholds fire outside the brightest object, and clip 4 gave every detector the
/// widest coverage and the most correct matches of the maps tried; ORB kept more matches with clip 2 under the study's
/// motions on simulated Kinect v2 IR and on synthetic IR from real images (docs/FEATURES.md has the measurements).
ToneMapOptions default_tone_map(const std::string& detector);

std::string to_string(ToneCurve curve);
/// "linear", "log" or "gamma"; throws recal::Error (kUsage) otherwise.
ToneCurve tone_curve_from_string(const std::string& name);

}  // namespace recal
