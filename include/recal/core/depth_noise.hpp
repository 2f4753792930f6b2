#pragma once
// Axial depth noise of a depth camera at normal incidence, the yardstick of every threshold that should follow the
// sensor (association gates, RANSAC inlier distances, the verdict, the bump monitor):
//   sigma_z(z) = a + b z + c z^2   [mm], z in metres.
// Time-of-flight (Kinect v2, Fankhauser et al. 2015): a = 1.5, b = -0.5, c = 0.3 -> 1.3 mm at 1 m, 1.7 mm at 2 m,
// 3.0 mm at 3 m. Structured light (Kinect v1 / PrimeSense, Khoshelham & Elberink 2012: random error growing with
// z^2 to about 4 cm at 5 m, plus disparity quantisation): a = 0.5, b = 0, c = 1.6 -> 2.1 mm at 1 m, 6.9 mm at 2 m.

#include <algorithm>
#include <string>

namespace recal {

struct DepthNoiseModel {
  double a_mm = 1.5;          ///< [mm]
  double b_mm_per_m = -0.5;   ///< [mm / m]
  double c_mm_per_m2 = 0.3;   ///< [mm / m^2]

  /// sigma_z [m] at depth z_m [m]; at least 0.1 mm, so that no threshold collapses to zero.
  double sigma_m(double z_m) const {
    return std::max(0.1, a_mm + b_mm_per_m * z_m + c_mm_per_m2 * z_m * z_m) * 1e-3;
  }

  /// The model with every sigma multiplied by k (above the 0.1 mm floor).
  DepthNoiseModel scaled(double k) const { return {k * a_mm, k * b_mm_per_m, k * c_mm_per_m2}; }

  static DepthNoiseModel time_of_flight() { return {}; }
  static DepthNoiseModel structured_light() { return {0.5, 0.0, 1.6}; }

  bool operator==(const DepthNoiseModel& o) const {
    return a_mm == o.a_mm && b_mm_per_m == o.b_mm_per_m && c_mm_per_m2 == o.c_mm_per_m2;
  }
  bool operator!=(const DepthNoiseModel& o) const { return !(*this == o); }
  /// Throws recal::Error naming `context` unless every coefficient is finite and sigma is positive and below
  /// 10 cm over 0.2 - 5 m, the working range of the depth cameras recal serves.
  void validate(const std::string& context) const;
};

}  // namespace recal
