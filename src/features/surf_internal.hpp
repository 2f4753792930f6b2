#pragma once
// The two halves of recal's SURF (see include/recal/features/surf.hpp), sharing one integral image.

#include <opencv2/core.hpp>
#include <vector>

#include "integral_image.hpp"
#include "recal/features/surf.hpp"

namespace recal::detail {

/// Fast-Hessian detection (Bay et al. 2008, sec. 3), strongest first.
std::vector<cv::KeyPoint> surf_detect(const IntegralImage& integral, const cv::Mat& mask, const SurfOptions& options);

/// Orientation (sec. 4.3, unless upright) and descriptor (sec. 4.1) of each keypoint; `descriptors` gets one CV_32F
/// row per keypoint.
void surf_describe(const IntegralImage& integral, std::vector<cv::KeyPoint>& keypoints, const SurfOptions& options,
                   cv::Mat& descriptors);

/// Haar wavelet responses of side `side` (even) centred at pixel (x, y): right minus left half, bottom minus top.
inline void haar_responses(const IntegralImage& integral, int x, int y, int side, float& dx, float& dy) {
  const int h = side / 2;
  const int x0 = x - h, x1 = x + h, y0 = y - h, y1 = y + h;
  if (x0 >= 0 && y0 >= 0 && x1 <= integral.width() && y1 <= integral.height()) {
    dx = static_cast<float>(integral.box_unchecked(x, y0, x1, y1) - integral.box_unchecked(x0, y0, x, y1));
    dy = static_cast<float>(integral.box_unchecked(x0, y, x1, y1) - integral.box_unchecked(x0, y0, x1, y));
  } else {
    dx = static_cast<float>(integral.box(x, y0, x1, y1) - integral.box(x0, y0, x, y1));
    dy = static_cast<float>(integral.box(x0, y, x1, y1) - integral.box(x0, y0, x1, y));
  }
}

}  // namespace recal::detail
