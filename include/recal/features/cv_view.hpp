#pragma once
// cv::Mat views of recal's plain images, without copying, and copies back.
//
// A view shares the pixel buffer: it is valid while the image lives and is not resized. Views of const images are
// for reading only (OpenCV has no const Mat; writing through one is a bug).

#include <opencv2/core.hpp>

#include "recal/core/image.hpp"

namespace recal {

/// CV_16UC1 view of a depth or IR image.
cv::Mat cv_view(const Image<std::uint16_t>& image);
/// CV_8UC1 view of a grey image.
cv::Mat cv_view(const GrayImage& image);
/// CV_8UC3 view of a colour image, channels in R, G, B order (not OpenCV's B, G, R).
cv::Mat cv_view(const ColorImage& image);

/// Copies an 8-bit single-channel Mat into a GrayImage. Throws recal::Error for another type.
GrayImage to_gray_image(const cv::Mat& mat);
/// Copies an 8-bit three-channel Mat, channels in R, G, B order, into a ColorImage. Throws recal::Error for another
/// type.
ColorImage to_color_image(const cv::Mat& mat);
/// Copies a 16-bit single-channel Mat into a 16-bit image. Throws recal::Error for another type.
Image<std::uint16_t> to_image16(const cv::Mat& mat);
/// Luma (ITU-R BT.601 weights, as cv::COLOR_RGB2GRAY) of a colour image.
GrayImage to_gray(const ColorImage& image);

}  // namespace recal
