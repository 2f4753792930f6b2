#include "recal/features/cv_view.hpp"

#include <opencv2/imgproc.hpp>

#include "recal/core/error.hpp"

namespace recal {

static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes to be viewed as CV_8UC3");

namespace {

template <typename Pixel>
cv::Mat view_of(const Image<Pixel>& image, int type) {
  if (image.empty()) return cv::Mat();
  if (image.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw Error("cv_view: image has " + std::to_string(image.size()) + " pixels, expected width * height",
                ErrorKind::kUsage);
  }
  // OpenCV has no const Mat; the const_cast is confined to this read-only view (see the header).
  return cv::Mat(image.height, image.width, type, const_cast<Pixel*>(image.pixels.data()));
}

template <typename Pixel>
Image<Pixel> copy_of(const cv::Mat& mat, int type, const char* what) {
  if (mat.type() != type) {
    throw Error(std::string("to_") + what + ": expected a " + what + " matrix, got OpenCV type " +
                    std::to_string(mat.type()),
                ErrorKind::kUsage);
  }
  Image<Pixel> image(mat.cols, mat.rows);
  for (int v = 0; v < mat.rows; ++v) {
    const Pixel* row = mat.ptr<Pixel>(v);
    std::copy(row, row + mat.cols, image.pixels.begin() + static_cast<std::ptrdiff_t>(image.index(0, v)));
  }
  return image;
}

}  // namespace

cv::Mat cv_view(const Image<std::uint16_t>& image) { return view_of(image, CV_16UC1); }
cv::Mat cv_view(const GrayImage& image) { return view_of(image, CV_8UC1); }
cv::Mat cv_view(const ColorImage& image) { return view_of(image, CV_8UC3); }

GrayImage to_gray_image(const cv::Mat& mat) { return copy_of<std::uint8_t>(mat, CV_8UC1, "gray_image"); }
ColorImage to_color_image(const cv::Mat& mat) { return copy_of<Rgb8>(mat, CV_8UC3, "color_image"); }
Image<std::uint16_t> to_image16(const cv::Mat& mat) { return copy_of<std::uint16_t>(mat, CV_16UC1, "image16"); }

GrayImage to_gray(const ColorImage& image) {
  GrayImage gray(image.width, image.height);
  if (image.empty()) return gray;
  cv::Mat out = cv_view(gray);
  cv::cvtColor(cv_view(image), out, cv::COLOR_RGB2GRAY);
  return gray;
}

}  // namespace recal
