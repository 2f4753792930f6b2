#pragma once
// SURF: Speeded-Up Robust Features (Bay, Tuytelaars, Van Gool, ECCV 2006; Bay, Ess, Tuytelaars, Van Gool, CVIU 2008),
// written for recal from the papers (Debian's OpenCV has no xfeatures2d).
//
// Detection (CVIU 2008, sec. 3): box-filter approximations Dxx, Dyy, Dxy of the Gaussian second derivatives,
// evaluated on an integral image in constant time per pixel and scale; responses normalised by the filter area;
//   det(H_approx) = Dxx Dyy - (0.9 Dxy)^2                                    (eq. 4)
// Scale space: octave o (0-based), layer i: filter side L = 3 (2^(o+1) (i + 1) + 1) = 9, 15, 21, 27 | 15, 27, 39,
// 51 | 27, 51, ...; the sampling step doubles per octave. A keypoint is a 3x3x3 maximum of det above the
// threshold, refined by fitting a 3D quadratic (Brown & Lowe 2002); scale s = 1.2 L / 9.
// Orientation (sec. 4.3): Haar responses of side 4s at step s within radius 6s, Gaussian weighted (sigma = 2s);
// the longest sum vector over a sliding window of pi/3 gives the angle. Upright SURF (U-SURF) skips this.
// Descriptor (sec. 4.1): a 20s square aligned with the orientation, 4x4 sub-regions of 5x5 samples, Haar responses
// of side 2s weighted by a Gaussian (sigma = 3.3s), per sub-region (sum dx, sum dy, sum |dx|, sum |dy|) -> 64-D,
// unit length. Extended (128-D): the sums of dx, |dx| split by the sign of dy and those of dy, |dy| by the sign of dx.
//
// Units: thresholds apply to det(H_approx) of area-normalised responses on intensities 0..255 (the scale of
// OpenCV's hessianThreshold). Keypoint size is the filter side L [px]; angle in degrees (clockwise on screen, 0 for
// upright); class_id the sign of the Laplacian Dxx + Dyy; response det(H_approx) at the refined maximum.
// Thread-safety: const methods, safe to call concurrently. Results do not depend on num_threads.

#include <opencv2/core.hpp>
#include <vector>

namespace recal {

struct SurfOptions {
  double hessian_threshold = 100.0;  ///< minimum det(H_approx), see above
  /// 1..6. Two by default: on 512 x 424 frames the keypoints of octaves 3 and 4 (s > 5 px) localise to several
  /// pixels only and repeat poorly under rotation, which costs more than they add when keypoints are lifted to 3D
  /// (docs/FEATURES.md has the measurement). The paper's four remain a parameter.
  int octaves = 2;
  int layers = 4;                    ///< filter sizes per octave (>= 3); maxima are sought in the inner layers-2
  int initial_step = 1;              ///< sampling step of the first octave [px], doubled per octave (1 or 2)
  bool extended = false;             ///< 128-D instead of 64-D
  bool upright = false;              ///< U-SURF: no orientation, angle 0
  int max_features = 0;              ///< keep the strongest this many; 0 = all
  int num_threads = 1;

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

struct SurfTimings {
  double integral_ms = 0;  ///< integral image
  double detect_ms = 0;    ///< responses, maxima, interpolation
  double describe_ms = 0;  ///< orientation and descriptor
};

class Surf {
 public:
  explicit Surf(SurfOptions options = {});

  const SurfOptions& options() const { return options_; }
  int descriptor_size() const { return options_.extended ? 128 : 64; }

  /// Keypoints of a CV_8UC1 image where `mask` (CV_8UC1, same size, empty: everywhere) is non-zero, strongest
  /// first (ties by position).
  std::vector<cv::KeyPoint> detect(const cv::Mat& gray8, const cv::Mat& mask = cv::Mat()) const;
  /// Assigns orientations (unless upright) and returns one CV_32F row of descriptor_size() per keypoint. Works on
  /// keypoints from any detector: their size is read as the filter side L (s = 1.2 size / 9).
  cv::Mat describe(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints) const;
  /// Both, sharing the integral image.
  void detect_and_describe(const cv::Mat& gray8, const cv::Mat& mask, std::vector<cv::KeyPoint>& keypoints,
                           cv::Mat& descriptors, SurfTimings* timings = nullptr) const;

 private:
  SurfOptions options_;
};

}  // namespace recal
