#include "agreement_picture.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "recal/features/cv_view.hpp"
#include "recal/io/image_io.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/registration/patch_information.hpp"
#include "text_format.hpp"

namespace recal::cli {

void write_agreement_picture(const std::filesystem::path& file, const Recalibrator& recalibrator,
                             const Frame& current, const RecalibrationResult& result) {
  const ReferenceModel& model = recalibrator.reference();
  const Intrinsics& camera = model.calibration().camera;
  PointCloud cloud;
  model.backprojector().backproject(current.depth, cloud);
  // The comparison the verdict makes (the workspace alone when the bench moved), at every pixel.
  std::vector<PosedSample> samples;
  ConsistencyOptions check = recalibrator.options().consistency;
  check.stride = 1;
  check.samples = &samples;
  const bool bench = result.mode == MotionMode::kBenchMoved && model.has_workspace();
  check.reference_mask = bench ? &model.workspace_mask() : nullptr;
  check.invert_mask = false;
  compare_with_reference(cloud, result.T_reference_current, model.cloud(), camera, check);

  // Grey by reference depth, near far dark, over the depths the reference holds.
  const DepthImage& depth = model.depth();
  std::uint16_t low = 0xffff, high = 0;
  for (const std::uint16_t d : depth.pixels) {
    if (d == 0) continue;
    low = std::min(low, d);
    high = std::max(high, d);
  }
  const double span = std::max(1.0, static_cast<double>(high) - static_cast<double>(low));
  cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const std::uint16_t d = depth.at(u, v);
      if (d == 0) continue;
      const auto g = static_cast<uchar>(170.0 - 110.0 * (static_cast<double>(d) - low) / span);
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
    }
  }
  for (const PosedSample& s : samples) {
    const int u = static_cast<int>(s.pixel % static_cast<std::uint32_t>(camera.width));
    const int v = static_cast<int>(s.pixel / static_cast<std::uint32_t>(camera.width));
    image.at<cv::Vec3b>(v, u) = s.consistent ? cv::Vec3b(40, 170, 40) : cv::Vec3b(230, 40, 40);
  }
  const std::string verdict = result.accepted ? "accepted" : "REJECTED (" + to_string(result.reason) + ")";
  // The verdict's own counts (every second pixel); the colours are every pixel's.
  const ConsistencyCounts& counts = result.consistency;
  const std::string line = verdict + ": " + fixed(100 * counts.agreement(), 1) + "% agree (green), " +
                           std::to_string(counts.near_miss) + " near misses (red)";
  cv::rectangle(image, cv::Point(0, 0), cv::Point(camera.width - 1, 22), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(image, line, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(235, 235, 235), 1,
              cv::LINE_AA);
  write_color_png(file, to_color_image(image));
}

}  // namespace recal::cli
