#pragma once
// Integral image (summed-area table, Crow 1984; Viola & Jones 2001) of an 8-bit image: the sum over any axis-aligned
// box in four lookups, whatever its size. This is what makes SURF's box filters cost the same at every scale.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace recal::detail {

class IntegralImage {
 public:
  /// `gray8`: CV_8UC1. 32-bit sums suffice up to 8.4 megapixels of 255 (2^31 / 255).
  explicit IntegralImage(const cv::Mat& gray8) {
    cv::integral(gray8, sum_, CV_32S);
    width_ = gray8.cols;
    height_ = gray8.rows;
    stride_ = static_cast<std::ptrdiff_t>(sum_.step1());
    data_ = sum_.ptr<int>(0);
  }

  int width() const { return width_; }
  int height() const { return height_; }

  /// Row y of the table (y in [0, height]): entry x is the sum of the pixels above row y and left of column x.
  const int* row(int y) const { return data_ + y * stride_; }
  std::ptrdiff_t stride() const { return stride_; }

  /// Sum of the pixels in columns [x0, x1) and rows [y0, y1); the box must lie inside the image.
  int box_unchecked(int x0, int y0, int x1, int y1) const {
    const int* top = data_ + y0 * stride_;
    const int* bottom = data_ + y1 * stride_;
    return bottom[x1] - bottom[x0] - top[x1] + top[x0];
  }

  /// Same, with the box clipped to the image (pixels outside count as 0).
  int box(int x0, int y0, int x1, int y1) const {
    x0 = clamp(x0, width_);
    x1 = clamp(x1, width_);
    y0 = clamp(y0, height_);
    y1 = clamp(y1, height_);
    if (x1 <= x0 || y1 <= y0) return 0;
    return box_unchecked(x0, y0, x1, y1);
  }

 private:
  static int clamp(int value, int limit) { return value < 0 ? 0 : (value > limit ? limit : value); }

  cv::Mat sum_;  // (height + 1) x (width + 1), sum_(y, x) = sum of pixels with row < y and column < x
  const int* data_ = nullptr;
  std::ptrdiff_t stride_ = 0;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace recal::detail
