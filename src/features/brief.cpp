#include "recal/features/brief.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

// Standard normal deviates by the Box-Muller transform on 53-bit uniforms from mt19937_64, whose output sequence
// the C++ standard fixes; std::normal_distribution's algorithm is implementation-defined.
class PortableNormal {
 public:
  explicit PortableNormal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;          // [0, 1)
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return radius * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace

void BriefOptions::validate() const {
  if (bits != 128 && bits != 256 && bits != 512) throw Error("brief: bits must be 128, 256 or 512", ErrorKind::kUsage);
  if (patch_size < 16 || patch_size > 96) throw Error("brief: patch size must be 16..96 px", ErrorKind::kUsage);
  if (!(kernel_sigma > 0) || !std::isfinite(kernel_sigma)) {
    throw Error("brief: kernel sigma must be positive", ErrorKind::kUsage);
  }
  if (kernel_size < 3 || kernel_size % 2 == 0) throw Error("brief: kernel size must be odd and >= 3", ErrorKind::kUsage);
  if (num_threads < 1) throw Error("brief: num_threads must be >= 1", ErrorKind::kUsage);
}

Brief::Brief(BriefOptions options) : options_(options) {
  options_.validate();
  // Pattern G II (sec. 3.2): x_i, y_i ~ i.i.d. Gaussian(0, S^2/25), i.e. sigma = S / 5, clipped to the patch.
  PortableNormal normal(options_.seed);
  const double sigma = options_.patch_size / 5.0;
  const int limit = options_.patch_size / 2 - 1;
  auto draw = [&] {
    return std::clamp(static_cast<int>(std::lround(sigma * normal())), -limit, limit);
  };
  pattern_.resize(static_cast<std::size_t>(options_.bits));
  int reach = 0;
  double radius = 0;
  for (auto& pair : pattern_) {
    do {
      pair = {draw(), draw(), draw(), draw()};
    } while (pair[0] == pair[2] && pair[1] == pair[3]);  // a pixel compared with itself carries no information
    for (int k = 0; k < 4; ++k) reach = std::max(reach, std::abs(pair[static_cast<std::size_t>(k)]));
    radius = std::max({radius, std::hypot(pair[0], pair[1]), std::hypot(pair[2], pair[3])});
  }
  // A steered pattern reaches as far as its farthest point in any direction (+1 for rounding after rotation).
  border_ = options_.oriented ? static_cast<int>(std::ceil(radius)) + 1 : reach;
}

cv::Mat Brief::smooth(const cv::Mat& gray8) const {
  if (gray8.empty() || gray8.type() != CV_8UC1) {
    throw Error("brief: expected a non-empty 8-bit single-channel image", ErrorKind::kBadInput);
  }
  cv::Mat smoothed;
  cv::GaussianBlur(gray8, smoothed, cv::Size(options_.kernel_size, options_.kernel_size), options_.kernel_sigma,
                   options_.kernel_sigma, cv::BORDER_REFLECT_101);
  return smoothed;
}

cv::Mat Brief::describe(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints) const {
  return describe_smoothed(smooth(gray8), keypoints);
}

cv::Mat Brief::describe_smoothed(const cv::Mat& smoothed, std::vector<cv::KeyPoint>& keypoints) const {
  if (smoothed.empty() || smoothed.type() != CV_8UC1) {
    throw Error("brief: expected a non-empty 8-bit single-channel image", ErrorKind::kBadInput);
  }
  // Keep keypoints whose whole pattern lies inside the image.
  std::vector<cv::KeyPoint> kept;
  kept.reserve(keypoints.size());
  for (const cv::KeyPoint& kp : keypoints) {
    const int u = static_cast<int>(std::lround(kp.pt.x)), v = static_cast<int>(std::lround(kp.pt.y));
    if (u >= border_ && v >= border_ && u < smoothed.cols - border_ && v < smoothed.rows - border_) kept.push_back(kp);
  }
  keypoints.swap(kept);

  const int bytes = descriptor_bytes();
  cv::Mat descriptors(static_cast<int>(keypoints.size()), bytes, CV_8U, cv::Scalar(0));
  const int n = static_cast<int>(keypoints.size());
  const bool oriented = options_.oriented;
  // An unsteered test reads two pixels at fixed offsets from the keypoint: in bytes of this image, two per bit.
  const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(smoothed.step[0]);
  std::vector<std::ptrdiff_t> offsets;
  offsets.reserve(2 * pattern_.size());
  for (const std::array<int, 4>& p : pattern_) {
    offsets.push_back(p[1] * step + p[0]);
    offsets.push_back(p[3] * step + p[2]);
  }
#pragma omp parallel for num_threads(options_.num_threads) schedule(static) if (options_.num_threads > 1)
  for (int k = 0; k < n; ++k) {
    const cv::KeyPoint& kp = keypoints[static_cast<std::size_t>(k)];
    const int u = static_cast<int>(std::lround(kp.pt.x)), v = static_cast<int>(std::lround(kp.pt.y));
    std::uint8_t* out = descriptors.ptr<std::uint8_t>(k);
    const bool steer = oriented && kp.angle >= 0;
    if (!steer) {
      // eq. (1), eight tests per byte, bit i of the descriptor from test i.
      const std::uint8_t* centre = smoothed.ptr<std::uint8_t>(v) + u;
      const std::ptrdiff_t* o = offsets.data();
      for (int byte = 0; byte < bytes; ++byte, o += 16) {
        unsigned value = 0;
        for (int b = 0; b < 8; ++b) value |= static_cast<unsigned>(centre[o[2 * b]] < centre[o[2 * b + 1]]) << b;
        out[byte] = static_cast<std::uint8_t>(value);
      }
      continue;
    }
    const double theta = deg_to_rad(kp.angle);
    const double co = std::cos(theta), si = std::sin(theta);
    for (int i = 0; i < options_.bits; ++i) {
      // The pattern turned by the keypoint's angle (steered BRIEF, Rublee et al. 2011 sec. 4.1), rounded to pixels.
      const std::array<int, 4>& p = pattern_[static_cast<std::size_t>(i)];
      const int x1 = static_cast<int>(std::lround(co * p[0] - si * p[1]));
      const int y1 = static_cast<int>(std::lround(si * p[0] + co * p[1]));
      const int x2 = static_cast<int>(std::lround(co * p[2] - si * p[3]));
      const int y2 = static_cast<int>(std::lround(si * p[2] + co * p[3]));
      // eq. (1): tau(p; x, y) = 1 if p(x) < p(y)
      const bool bit = smoothed.at<std::uint8_t>(v + y1, u + x1) < smoothed.at<std::uint8_t>(v + y2, u + x2);
      out[i >> 3] = static_cast<std::uint8_t>(out[i >> 3] | (static_cast<unsigned>(bit) << (i & 7)));
    }
  }
  return descriptors;
}

int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
  int distance = 0;
  int i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t x = 0, y = 0;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    distance += __builtin_popcountll(x ^ y);
  }
  for (; i < bytes; ++i) distance += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return distance;
}

}  // namespace recal
