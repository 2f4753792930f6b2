#pragma once
// Images for the feature tests: real grey frames from the shared datasets, cropped to the Kinect v2 IR size
// (512 x 424), and 16-bit IR frames synthesised from them so tone mapping and detectors see a realistic dynamic range.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace recal::testing {

constexpr int kIrWidth = 512;
constexpr int kIrHeight = 424;

/// The central 512 x 424 of an image (or the image when it is not larger).
cv::Mat crop_to_ir_size(const cv::Mat& image);
/// Reads a colour or grey image as 8-bit grey, cropped to 512 x 424. Empty when the file is missing.
cv::Mat load_gray_ir_size(const std::filesystem::path& file);
/// Grey images of the real datasets present: TUM fr1_xyz, 7-Scenes, Redwood (shared data); empty when none is.
std::vector<cv::Mat> real_test_images();

/// The IR frame (CV_16UC1, 640 x 576) and depth (CV_16UC1, mm) of the real Azure Kinect recording in the shared
/// data, imported into `scratch`; empty when the recording is missing.
struct AzureFrame {
  cv::Mat ir16, depth16;
};
AzureFrame azure_kinect_frame(const std::filesystem::path& scratch);

/// Adds zero-mean Gaussian noise of `sigma` grey levels (seeded), saturating.
cv::Mat add_noise(const cv::Mat& gray8, double sigma, std::uint64_t seed);

/// A 16-bit active-IR frame synthesised from an 8-bit albedo image and a depth map [m] (CV_32F; <= 0: no return):
/// amplitude = gain * albedo / z^2 * vignetting (cos^4 of the field angle), shot-like noise (sigma proportional to
/// sqrt(amplitude)) and `hot_spots` saturated specular blobs. Without depth, z = 1.5 m everywhere.
cv::Mat synthetic_ir(const cv::Mat& albedo8, const cv::Mat& depth_m, std::uint64_t seed, int hot_spots = 6,
                     double gain = 6000.0);

}  // namespace recal::testing
