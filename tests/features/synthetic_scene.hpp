#pragma once
// A small work cell rendered exactly, for registration tests with a known pose: textured planes (a bench and a
// wall), a pinhole camera, 16-bit IR (albedo / z^2, noise) and depth in millimetres (axial noise optional).

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"

namespace recal::testing {

struct TexturedPlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< world [m]
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();  ///< texture axes in the plane, unit, orthogonal
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  cv::Mat texture;       ///< CV_8UC1, tiled
  double texel_m = 0.002;
};

/// A procedural texture: random discs, rectangles and lines of random grey on a mid-grey ground (seeded).
cv::Mat procedural_texture(int size, std::uint64_t seed);

/// A bench (z = 0, 1.6 x 1.0 m) and a wall behind it, with procedural textures.
std::vector<TexturedPlane> work_cell();

/// Kinect v2 calibration (512 x 424, 1 mm depth units, 0.5 - 4.5 m) placed at `T_world_camera`.
Calibration work_cell_calibration(const Eigen::Isometry3d& T_world_camera);

/// Camera looking down at the bench from about 1.3 m, as in the study.
Eigen::Isometry3d overhead_camera();

/// Renders depth (mm, 0 = no surface) and IR of `planes` seen by `calibration` at `T_world_camera`.
/// depth_noise_mm: sigma of Gaussian depth noise; ir_noise: relative amplitude noise.
Frame render(const std::vector<TexturedPlane>& planes, const Calibration& calibration,
             const Eigen::Isometry3d& T_world_camera, std::uint64_t seed, double depth_noise_mm = 0.0,
             double ir_noise = 0.01);

}  // namespace recal::testing
