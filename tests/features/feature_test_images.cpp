#include "feature_test_images.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "recal/features/cv_view.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "support/test_data.hpp"

namespace recal::testing {

cv::Mat crop_to_ir_size(const cv::Mat& image) {
  const int w = std::min(kIrWidth, image.cols), h = std::min(kIrHeight, image.rows);
  return image(cv::Rect((image.cols - w) / 2, (image.rows - h) / 2, w, h)).clone();
}

cv::Mat load_gray_ir_size(const std::filesystem::path& file) {
  if (file.empty()) return {};
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  return image.empty() ? image : crop_to_ir_size(image);
}

std::vector<cv::Mat> real_test_images() {
  std::vector<cv::Mat> images;
  for (const char* relative : {"tum_fr1_xyz_dvo_pairs/case_1/img_prev.png",
                               "7scenes_tsdf_fusion_sample/rgbd-frames/frame-000150.color.png",
                               "open3d_redwood_livingroom1_sample/color/00000.jpg"}) {
    cv::Mat image = load_gray_ir_size(shared_data(relative));
    if (!image.empty()) images.push_back(image);
  }
  return images;
}

AzureFrame azure_kinect_frame(const std::filesystem::path& scratch) {
  const std::filesystem::path mkv = shared_data("azure_kinect_pyk4a_recording/recording.mkv");
  if (mkv.empty()) return {};
  const std::filesystem::path recording = scratch / "azure";
  if (!std::filesystem::exists(recording)) import_dataset(mkv, recording);
  const RecordingReader reader(recording);
  const Frame frame = reader.read_frame(reader.frame_indices().front());
  return {cv_view(*frame.ir).clone(), cv_view(frame.depth).clone()};
}

cv::Mat add_noise(const cv::Mat& gray8, double sigma, std::uint64_t seed) {
  return add_gaussian_noise(gray8, sigma, seed);
}

cv::Mat synthetic_ir(const cv::Mat& albedo8, const cv::Mat& depth_m, std::uint64_t seed, int hot_spots, double gain) {
  CV_Assert(albedo8.type() == CV_8UC1);
  CV_Assert(depth_m.empty() || (depth_m.type() == CV_32F && depth_m.size() == albedo8.size()));
  cv::RNG rng(seed);
  cv::Mat ir(albedo8.size(), CV_16UC1);
  const double cx = albedo8.cols / 2.0, cy = albedo8.rows / 2.0, f = 365.0;
  for (int v = 0; v < albedo8.rows; ++v) {
    for (int u = 0; u < albedo8.cols; ++u) {
      const double z = depth_m.empty() ? 1.5 : depth_m.at<float>(v, u);
      if (!(z > 0)) {
        ir.at<std::uint16_t>(v, u) = 0;
        continue;
      }
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / (f * f);
      const double cos2 = 1.0 / (1.0 + r2);
      const double amplitude = gain * (albedo8.at<std::uint8_t>(v, u) + 8.0) / 255.0 / (z * z) * cos2 * cos2;
      const double noisy = amplitude + rng.gaussian(1.0) * std::sqrt(amplitude) * 2.0;
      ir.at<std::uint16_t>(v, u) = cv::saturate_cast<std::uint16_t>(noisy);
    }
  }
  for (int i = 0; i < hot_spots; ++i) {
    const cv::Point centre(rng.uniform(0, ir.cols), rng.uniform(0, ir.rows));
    cv::circle(ir, centre, rng.uniform(2, 6), cv::Scalar(65535), cv::FILLED);
  }
  return ir;
}

}  // namespace recal::testing
