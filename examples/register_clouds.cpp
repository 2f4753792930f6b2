// Registers two clouds with the one-call API and checks the result against the motion that made them.
// Needs only the registration component (Eigen and nanoflann): find_package(recal COMPONENTS registration).
//
//   register_clouds            a built-in scene: a room corner with a box, moved by 3 cm and 2 degrees
#include <cstdio>

#include "recal/core/pose.hpp"
#include "recal/registration.hpp"

namespace {

// Three walls of a room corner and a box on the floor, sampled every 2 cm from `offset_m`: enough structure to pin
// all six directions of the motion (a single plane would leave three free).
recal::PointCloud corner_scene(float offset_m) {
  recal::PointCloud cloud;
  for (float a = offset_m; a < 1.0f; a += 0.02f) {
    for (float b = offset_m; b < 1.0f; b += 0.02f) {
      cloud.push_back({a, b, 0});  // floor
      cloud.push_back({a, 0, b});  // wall
      cloud.push_back({0, a, b});  // wall
      if (a < 0.3f && b < 0.3f) cloud.push_back({0.4f + a, 0.4f + b, 0.3f});  // box top
    }
  }
  return cloud;
}

}  // namespace

int main() {
  const recal::PointCloud target = corner_scene(0);
  // The source is the scene seen after the camera moved, sampled at other points of the same surfaces (5 mm off the
  // target's grid, as a second scan would be): its points mapped by the inverse of the true motion.
  const Eigen::Isometry3d T_target_source_true =
      recal::make_pose(Eigen::Vector3d(0.3, 0.2, 1.0).normalized(), recal::deg_to_rad(2.0), {0.03, -0.01, 0.02});
  recal::PointCloud source = corner_scene(0.005f);
  recal::transform_in_place(source, T_target_source_true.inverse());

  recal::RegistrationSettings settings;  // point-to-plane, kd-tree association; normals estimated
  settings.max_correspondence_distance_m = 0.1;
  settings.kernel = "huber";
  const recal::RegistrationResult result = recal::register_clouds(source, target, settings);

  const double error_mm = 1e3 * recal::translation_distance_m(result.T_target_source, T_target_source_true);
  const double error_deg =
      recal::rad_to_deg(recal::rotation_distance_rad(result.T_target_source, T_target_source_true));
  std::printf("%s after %d iterations, %zu inliers, rmse %.2f mm\n", recal::to_string(result.status).c_str(),
              result.iterations, result.num_inliers, 1e3 * result.inlier_rmse_m);
  std::printf("error against the true motion: %.3f mm, %.4f deg\n", error_mm, error_deg);
  return result.ok() && error_mm < 1.0 && error_deg < 0.05 ? 0 : 1;
}
