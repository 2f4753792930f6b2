#pragma once
// Pinhole camera with Brown–Conrady distortion (OpenCV's model: radial k1 k2 k3, tangential p1 p2, and the optional
// rational denominator k4 k5 k6 that Azure Kinect factory calibrations use).
//
// Frames: camera frame x right, y down, z forward (optical axis), metres. Pixel (u, v) has its centre at integer
// coordinates: pixel (0, 0) covers [-0.5, 0.5)^2, as in OpenCV.

#include <Eigen/Core>
#include <string>

namespace recal {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  ///< Brown–Conrady radial and tangential terms
  double k4 = 0, k5 = 0, k6 = 0;                  ///< rational denominator 1 + k4 r^2 + k5 r^4 + k6 r^6

  bool is_zero() const;
  bool operator==(const Distortion& other) const;
  bool operator!=(const Distortion& other) const { return !(*this == other); }

  /// Maps an undistorted normalised image point (x/z, y/z) to its distorted position.
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted) const;
  /// Inverse of distort() by Gauss–Newton on the forward model; exact to ~1e-12 inside the image.
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;
};

/// Distortion's coefficients in single precision, for the per-pixel loops (association, depth comparison).
struct DistortionF {
  float k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
  bool rational = false;  ///< k4, k5 or k6 non-zero: the radial factor has a denominator

  DistortionF() = default;
  explicit DistortionF(const Distortion& d);
};

/// The Brown–Conrady model on a normalised point (x, y) = (X/Z, Y/Z), in place: the one formula behind
/// Distortion::distort and the float and SIMD loops. `Coefficients` has Distortion's member names (Distortion,
/// DistortionF); T is double, float or a vector of lanes. Without a rational denominator (`rational` false) the
/// division by exactly 1 is skipped, which changes no bit.
template <class Coefficients, class T>
inline void distort_in_place(const Coefficients& k, bool rational, T& x, T& y) {
  using Scalar = decltype(k.k1);
  const Scalar one = 1, two = 2;
  const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const T numerator = one + k.k1 * r2 + k.k2 * r4 + k.k3 * r6;
  const T radial = rational ? numerator / (one + k.k4 * r2 + k.k5 * r4 + k.k6 * r6) : numerator;
  const T dx = x * radial + two * k.p1 * x * y + k.p2 * (r2 + two * x * x);
  const T dy = y * radial + k.p1 * (r2 + two * y * y) + two * k.p2 * x * y;
  x = dx;
  y = dy;
}

struct Intrinsics {
  int width = 0;   ///< [px]
  int height = 0;  ///< [px]
  double fx = 0, fy = 0;  ///< focal lengths [px]
  double cx = 0, cy = 0;  ///< principal point [px]
  Distortion distortion;

  /// Throws recal::Error (naming `context`, e.g. a file) unless sizes are positive, focal lengths positive and finite,
  /// the principal point finite and every distortion coefficient finite.
  void validate(const std::string& context) const;

  /// Projects a camera-frame point to pixel coordinates (distortion applied). z must be > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  /// Projects without distortion (the model of an undistorted or ideal camera).
  Eigen::Vector2d project_pinhole(const Eigen::Vector3d& p_camera) const;
  /// The ray through pixel (u, v) on the plane z = 1, distortion removed: p_camera = depth * ray.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const;

  bool contains(double u, double v) const { return u > -0.5 && v > -0.5 && u < width - 0.5 && v < height - 0.5; }
  bool operator==(const Intrinsics& other) const;
  bool operator!=(const Intrinsics& other) const { return !(*this == other); }

  /// Kinect v2 IR/depth camera (512x424), from a real device's calibration (iai_kinect2 serial 299150235147).
  static Intrinsics kinect_v2();
};

}  // namespace recal
