#pragma once
// Plain row-major images. The core stays free of OpenCV; io and features wrap these buffers as cv::Mat without
// copying (see recal/features/cv_view.hpp).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace recal {

template <typename Pixel>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<Pixel> pixels;  ///< row-major, width * height

  Image() = default;
  Image(int w, int h, Pixel fill = Pixel{})
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}

  bool empty() const { return pixels.empty(); }
  std::size_t size() const { return pixels.size(); }
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
  }
  Pixel& at(int u, int v) { return pixels[index(u, v)]; }
  const Pixel& at(int u, int v) const { return pixels[index(u, v)]; }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  bool same_size(int w, int h) const { return width == w && height == h; }
  template <typename Other>
  bool same_size(const Image<Other>& other) const { return width == other.width && height == other.height; }
};

using Rgb8 = std::array<std::uint8_t, 3>;

/// Raw depth in units of the calibration's depth_scale_m (Kinect v2: millimetres); invalid codes per calibration.
using DepthImage = Image<std::uint16_t>;
/// Raw 16-bit infrared amplitude.
using IrImage = Image<std::uint16_t>;
/// 8-bit colour registered to the depth pixel grid.
using ColorImage = Image<Rgb8>;
/// 8-bit single-channel image (masks, tone-mapped IR).
using GrayImage = Image<std::uint8_t>;

}  // namespace recal
