// iai_kinect2 intrinsics (OpenCV FileStorage YAML): any bytes in calib_ir.yaml.
#include <opencv2/core.hpp>

#include "fuzz_target.hpp"
#include "recal/io/importers.hpp"

namespace {

using namespace recal;

std::string yaml_with(const cv::Mat& K, const cv::Mat& D) {
  cv::FileStorage storage(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  storage << "cameraMatrix" << K << "distortionCoefficients" << D;
  return storage.releaseAndGetString();
}

void write_seeds(const std::filesystem::path& dir) {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 366.9, 0, 243.0, 0, 364.8, 207.7, 0, 0, 1);
  const cv::Mat D5 = (cv::Mat_<double>(1, 5) << 0.0966, -0.283, 1.6e-4, -5.1e-4, 0.105);
  const cv::Mat D8 = (cv::Mat_<double>(1, 8) << 0.0966, -0.283, 1.6e-4, -5.1e-4, 0.105, 0.01, 0.02, 0.03);
  fuzz::write_seed(dir, "five.yaml", yaml_with(K, D5));
  cv::Mat Kf, D4;
  K.convertTo(Kf, CV_32F);
  D5.colRange(0, 4).copyTo(D4);
  fuzz::write_seed(dir, "float_four.yaml", yaml_with(Kf, D4));
  fuzz::write_seed(dir, "eight.yaml", yaml_with(K, D8));
}

void fuzz_one(std::string_view input) {
  // The name tells the reader the image size (512x424 for an IR or depth calibration).
  const auto file = fuzz::write_scratch_file("calib_ir.yaml", input);
  const Intrinsics k = read_iai_kinect2_intrinsics(file);
  fuzz::check(k.width == 512 && k.height == 424, "calib_ir.yaml is not read as a 512x424 camera");
  k.validate("round trip");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
