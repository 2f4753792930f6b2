#include "overlay.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "recal/features/cv_view.hpp"
#include "recal/io/image_io.hpp"

namespace recal::cli {

namespace {

constexpr int kWidth = 900;
constexpr int kMargin = 40;  // title band [px]

// Density of one cloud per pixel of the view.
cv::Mat density(const PointCloud& cloud, const AlignedBox& region, OverlayView view, double scale, int height) {
  cv::Mat counts = cv::Mat::zeros(height, kWidth, CV_32F);
  const int vertical = view == OverlayView::kTop ? 1 : 2;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    if (!region.contains(p)) continue;
    const int u = static_cast<int>((p.x() - region.min.x()) * scale);
    const int v = height - 1 - static_cast<int>((p[vertical] - region.min[vertical]) * scale);
    if (u >= 0 && v >= kMargin && u < kWidth && v < height) counts.at<float>(v, u) += 1.0f;
  }
  return counts;
}

}  // namespace

void write_overlay(const std::filesystem::path& file, const PointCloud& reference_world,
                   const PointCloud& current_world, const AlignedBox& region, OverlayView view,
                   const std::string& title) {
  const int vertical = view == OverlayView::kTop ? 1 : 2;
  const double scale = kWidth / (region.max.x() - region.min.x());  // px per metre
  const int height = kMargin + static_cast<int>(std::ceil((region.max[vertical] - region.min[vertical]) * scale));
  // Each cloud's density saturates at a few points per pixel, so thin structures stay visible.
  cv::Mat a = density(reference_world, region, view, scale, height);
  cv::Mat b = density(current_world, region, view, scale, height);
  cv::Mat ka, kb;
  cv::GaussianBlur(a, ka, cv::Size(3, 3), 0);
  cv::GaussianBlur(b, kb, cv::Size(3, 3), 0);
  cv::Mat image(height, kWidth, CV_8UC3, cv::Scalar(24, 24, 24));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const float wa = std::min(1.0f, ka.at<float>(v, u) / 2.0f), wb = std::min(1.0f, kb.at<float>(v, u) / 2.0f);
      if (wa == 0 && wb == 0) continue;
      // Orange (255, 150, 30) for the reference, cyan (40, 200, 255) for the current; both: white.
      const float r = 255 * wa + 40 * wb * (1 - wa), g = 150 * wa + 200 * wb + 105 * wa * wb,
                  bl = 30 * wa + 255 * wb * (1 - 0.1f * wa) + 195 * wa * wb;
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uchar>(r), cv::saturate_cast<uchar>(g),
                                            cv::saturate_cast<uchar>(bl));
    }
  }
  cv::putText(image, title, cv::Point(12, 26), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(235, 235, 235), 1,
              cv::LINE_AA);
  const std::string legend = "orange: reference   cyan: current   white: both";
  cv::putText(image, legend, cv::Point(kWidth - 390, 26), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(190, 190, 190),
              1, cv::LINE_AA);
  // 10 cm scale bar.
  const int bar = static_cast<int>(0.1 * scale);
  cv::line(image, cv::Point(12, height - 14), cv::Point(12 + bar, height - 14), cv::Scalar(235, 235, 235), 2);
  cv::putText(image, "10 cm", cv::Point(16 + bar, height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  write_color_png(file, to_color_image(image));
}

}  // namespace recal::cli
