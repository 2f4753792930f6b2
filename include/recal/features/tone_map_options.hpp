#pragma once
// The settings of the IR tone map (tone_map.hpp has the method), without OpenCV: FeatureConfig, and through it the
// pipeline's public options, name them where no OpenCV include path is set.
//
// Thread-safety: plain values and free functions, safe to call concurrently.

#include <string>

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
