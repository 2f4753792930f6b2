// SURF orientation assignment and descriptor (Bay, Ess, Tuytelaars, Van Gool, CVIU 2008, sec. 4).

#include <algorithm>
#include <array>
#include <cmath>

#include "recal/core/pose.hpp"
#include "surf_internal.hpp"

namespace recal::detail {
namespace {

struct OrientationSample {
  float angle;  // atan2(dy, dx) [rad]
  float dx, dy;
};

// The circular neighbourhood of radius 6s sampled at step s, in units of s, with the Gaussian weight (sigma = 2s)
// of each sample: exp(-(i^2 + j^2) / (2 * 2^2)).
struct OrientationPattern {
  std::vector<std::array<int, 2>> offsets;
  std::vector<float> weights;
  OrientationPattern() {
    for (int j = -6; j <= 6; ++j) {
      for (int i = -6; i <= 6; ++i) {
        if (i * i + j * j >= 36) continue;
        offsets.push_back({i, j});
        weights.push_back(static_cast<float>(std::exp(-(i * i + j * j) / 8.0)));
      }
    }
  }
};

const OrientationPattern& orientation_pattern() {
  static const OrientationPattern pattern;
  return pattern;
}

// Gaussian weight (sigma = 3.3s) of the 20 x 20 descriptor samples, at (u - 9.5, v - 9.5) in units of s.
struct DescriptorWeights {
  std::array<float, 400> w{};
  DescriptorWeights() {
    for (int v = 0; v < 20; ++v) {
      for (int u = 0; u < 20; ++u) {
        const double lx = u - 9.5, ly = v - 9.5;
        w[static_cast<std::size_t>(v * 20 + u)] = static_cast<float>(std::exp(-(lx * lx + ly * ly) / (2.0 * 3.3 * 3.3)));
      }
    }
  }
};

const DescriptorWeights& descriptor_weights() {
  static const DescriptorWeights weights;
  return weights;
}

// atan2 to about 1e-5 rad from the rational approximation of atan on [-1, 1] (Abramowitz & Stegun 1964, 4.4.49),
// several times cheaper than std::atan2; the orientation only compares angles against a pi/3 window.
float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  if (ax == 0 && ay == 0) return 0.0f;
  const bool swap = ay > ax;
  const float z = swap ? ax / ay : ay / ax;  // in [0, 1]
  const float z2 = z * z;
  float a = z * (0.9998660f + z2 * (-0.3302995f + z2 * (0.1801410f + z2 * (-0.0851330f + z2 * 0.0208351f))));
  if (swap) a = static_cast<float>(kPi / 2) - a;
  if (x < 0) a = static_cast<float>(kPi) - a;
  return y < 0 ? -a : a;
}

// Even wavelet side closest to `length`, at least 2 [px].
int even_side(double length) { return std::max(2, 2 * static_cast<int>(std::lround(length / 2.0))); }

// Sec. 4.3: the dominant direction of Gaussian-weighted Haar responses (side 4s) within radius 6s: the longest sum
// vector over all windows of pi/3. The window slides over the sorted sample angles, so every distinct window is
// visited exactly once.
float dominant_orientation(const IntegralImage& ii, float x, float y, float s, std::vector<OrientationSample>& samples) {
  const OrientationPattern& pattern = orientation_pattern();
  const int side = even_side(4.0 * s);
  samples.clear();
  for (std::size_t k = 0; k < pattern.offsets.size(); ++k) {
    const int px = cvRound(x + static_cast<float>(pattern.offsets[k][0]) * s);
    const int py = cvRound(y + static_cast<float>(pattern.offsets[k][1]) * s);
    float dx = 0, dy = 0;
    haar_responses(ii, px, py, side, dx, dy);
    dx *= pattern.weights[k];
    dy *= pattern.weights[k];
    if (dx == 0 && dy == 0) continue;
    samples.push_back({fast_atan2(dy, dx), dx, dy});
  }
  if (samples.empty()) return 0.0f;
  std::sort(samples.begin(), samples.end(), [](const OrientationSample& a, const OrientationSample& b) {
    return a.angle < b.angle;
  });
  const std::size_t n = samples.size();
  const double window = kPi / 3.0;
  double sum_x = 0, sum_y = 0, best_norm = -1, best_x = 0, best_y = 0;
  std::size_t end = 0;  // one past the last sample in the window, counted around the circle (index mod n)
  for (std::size_t start = 0; start < n; ++start) {
    if (end < start) {
      end = start;
      sum_x = sum_y = 0;
    }
    // Grow the window to cover [angle(start), angle(start) + pi/3).
    while (end < start + n) {
      const OrientationSample& e = samples[end % n];
      const double a = e.angle + (end >= n ? 2.0 * kPi : 0.0);
      if (a - samples[start].angle >= window) break;
      sum_x += e.dx;
      sum_y += e.dy;
      ++end;
    }
    const double norm = sum_x * sum_x + sum_y * sum_y;
    if (norm > best_norm) {
      best_norm = norm;
      best_x = sum_x;
      best_y = sum_y;
    }
    sum_x -= samples[start].dx;  // the window moves past `start`
    sum_y -= samples[start].dy;
  }
  return static_cast<float>(std::atan2(best_y, best_x));
}

// Sec. 4.1: 20s window aligned with `theta`, 4x4 sub-regions of 5x5 samples at step s; Haar side 2s; responses
// rotated into the keypoint frame and weighted by a Gaussian (sigma = 3.3s) centred at the keypoint.
void describe_one(const IntegralImage& ii, float x, float y, float s, float theta, bool extended, float* out) {
  const int dims = extended ? 128 : 64;
  std::fill(out, out + dims, 0.0f);
  const int side = even_side(2.0 * s);
  const float co = std::cos(theta), si = std::sin(theta);
  const DescriptorWeights& weights = descriptor_weights();
  for (int v = 0; v < 20; ++v) {
    const float ly = (static_cast<float>(v) - 9.5f);  // sample coordinates in units of s, keypoint frame
    for (int u = 0; u < 20; ++u) {
      const float lx = (static_cast<float>(u) - 9.5f);
      const int px = cvRound(x + s * (co * lx - si * ly));
      const int py = cvRound(y + s * (si * lx + co * ly));
      float rx = 0, ry = 0;
      haar_responses(ii, px, py, side, rx, ry);
      const float w = weights.w[static_cast<std::size_t>(v * 20 + u)];
      // Responses in the keypoint frame: "horizontal" along the orientation.
      const float dx = w * (co * rx + si * ry);
      const float dy = w * (-si * rx + co * ry);
      const int region = (v / 5) * 4 + (u / 5);
      if (!extended) {
        float* d = out + region * 4;
        d[0] += dx;
        d[1] += dy;
        d[2] += std::abs(dx);
        d[3] += std::abs(dy);
      } else {
        float* d = out + region * 8;
        // Sec. 4.1, extended SURF: dx sums split by the sign of dy, dy sums by the sign of dx.
        if (dy >= 0) {
          d[0] += dx;
          d[1] += std::abs(dx);
        } else {
          d[2] += dx;
          d[3] += std::abs(dx);
        }
        if (dx >= 0) {
          d[4] += dy;
          d[5] += std::abs(dy);
        } else {
          d[6] += dy;
          d[7] += std::abs(dy);
        }
      }
    }
  }
  // Unit length: invariance to contrast (a scale factor on the intensities).
  double norm2 = 0;
  for (int k = 0; k < dims; ++k) norm2 += static_cast<double>(out[k]) * out[k];
  if (norm2 > 0) {
    const float inv = static_cast<float>(1.0 / std::sqrt(norm2));
    for (int k = 0; k < dims; ++k) out[k] *= inv;
  }
}

}  // namespace

void surf_describe(const IntegralImage& ii, std::vector<cv::KeyPoint>& keypoints, const SurfOptions& options,
                   cv::Mat& descriptors) {
  const int dims = options.extended ? 128 : 64;
  descriptors.create(static_cast<int>(keypoints.size()), dims, CV_32F);
  const int n = static_cast<int>(keypoints.size());
#pragma omp parallel num_threads(options.num_threads) if (options.num_threads > 1)
  {
    std::vector<OrientationSample> samples;
    samples.reserve(orientation_pattern().offsets.size());
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      cv::KeyPoint& kp = keypoints[static_cast<std::size_t>(k)];
      const float s = std::max(0.1f, 1.2f * kp.size / 9.0f);  // sec. 3.3: s = 1.2 L / 9
      float theta = 0.0f;
      if (!options.upright) {
        theta = dominant_orientation(ii, kp.pt.x, kp.pt.y, s, samples);
        float degrees = static_cast<float>(rad_to_deg(theta));
        if (degrees < 0) degrees += 360.0f;
        if (degrees >= 360.0f) degrees -= 360.0f;
        kp.angle = degrees;
      } else {
        kp.angle = 0.0f;
      }
      describe_one(ii, kp.pt.x, kp.pt.y, s, theta, options.extended, descriptors.ptr<float>(k));
    }
  }
}

}  // namespace recal::detail
