#pragma once
// BRIEF: Binary Robust Independent Elementary Features (Calonder, Lepetit, Strecha, Fua, ECCV 2010), written for
// recal from the paper.
//
// The patch around a keypoint is smoothed with a Gaussian (the paper's sigma = 2 px, 9 x 9 kernel, sec. 3.1); bit i
// is the test tau(p; x_i, y_i) = [p(x_i) < p(y_i)] (eq. 1) for n_d pairs drawn once from the isotropic Gaussian
// pattern G II, (X, Y) ~ i.i.d. Gaussian(0, S^2 / 25) with S the patch side (sec. 3.2), clipped to the patch.
// The pattern comes from a fixed seed through std::mt19937_64 and a Box-Muller transform written here (the
// standard library's normal_distribution differs between implementations), so descriptors are the same on every
// platform. Descriptors are compared by Hamming distance.
//
// BRIEF proper is not rotation invariant (the paper's point: upright is enough when the camera does not roll). With
// `oriented` the pattern is rotated by each keypoint's angle (the steering of Rublee et al. 2011), for keypoints
// that carry one. Bits are stored least significant first: bit i is (byte i / 8) >> (i % 8) & 1.
// Thread-safety: const methods, safe to call concurrently. Results do not depend on num_threads.

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace recal {

struct BriefOptions {
  int bits = 256;                   ///< n_d: 128, 256 or 512
  int patch_size = 48;              ///< S [px], 16..96
  double kernel_sigma = 2.0;        ///< Gaussian smoothing [px]
  int kernel_size = 9;              ///< odd, [px]
  bool oriented = false;            ///< steer the pattern by KeyPoint::angle (when >= 0)
  std::uint64_t seed = 0x42524945;  ///< sampling pattern seed ("BRIE")
  int num_threads = 1;

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

class Brief {
 public:
  explicit Brief(BriefOptions options = {});

  const BriefOptions& options() const { return options_; }
  int descriptor_bytes() const { return options_.bits / 8; }
  /// The test pairs (x1, y1, x2, y2) [px] relative to the keypoint.
  const std::vector<std::array<int, 4>>& pattern() const { return pattern_; }
  /// Keypoints closer than this to the border [px] cannot be described and are dropped by describe().
  int border() const { return border_; }

  /// Smooths `gray8` (CV_8UC1) and describes each keypoint; keypoints too close to the border are removed from
  /// `keypoints`. Returns one CV_8U row of descriptor_bytes() per remaining keypoint.
  cv::Mat describe(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints) const;
  /// Same on an image already smoothed with this kernel (to share one smoothing between several calls).
  cv::Mat describe_smoothed(const cv::Mat& smoothed8, std::vector<cv::KeyPoint>& keypoints) const;
  /// The smoothing describe() applies.
  cv::Mat smooth(const cv::Mat& gray8) const;

 private:
  BriefOptions options_;
  std::vector<std::array<int, 4>> pattern_;
  int border_ = 0;
};

/// Hamming distance of two bit strings of `bytes` bytes.
int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes);

}  // namespace recal
