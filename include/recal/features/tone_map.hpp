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
// default_tone_map() (tone_map_options.hpp, with the options) gives the choice per detector (docs/FEATURES.md shows
// why).
//
// Thread-safety: free functions, safe to call concurrently.

#include <opencv2/core.hpp>
#include <string>

#include "recal/core/image.hpp"
#include "recal/features/tone_map_options.hpp"

namespace recal {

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

}  // namespace recal
