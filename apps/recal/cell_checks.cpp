#include "cell_checks.hpp"

#include "recal/core/error.hpp"
#include "recal/geometry/backproject.hpp"
#include "text_format.hpp"

namespace recal::cli {

double workspace_share(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_world_camera,
                       const AlignedBox& workspace) {
  const PointCloud world = backproject(frame, calibration, T_world_camera);
  std::size_t valid = 0, inside = 0;
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (!world.is_valid(i)) continue;
    ++valid;
    inside += workspace.contains(world.points[i].cast<double>());
  }
  return valid == 0 ? 0.0 : static_cast<double>(inside) / static_cast<double>(valid);
}

Eigen::Isometry3d capture_pose(const Calibration& c) {
  return c.reference ? c.reference->T_world_camera : c.T_world_camera;
}

void check_camera_distance(const Eigen::Isometry3d& T_world_camera, const std::string& file) {
  const double distance = T_world_camera.translation().norm();
  if (distance > kMaxCameraDistanceM) {
    throw Error(file, "T_world_camera puts the camera " + fixed(distance, 3) + " m from the world origin, beyond " +
                          "the sensor's range (" + fixed(kMaxCameraDistanceM, 0) + " m): did you type millimetres? " +
                          "The translation is in metres");
  }
}

void check_workspace_share(double share, const std::string& file, const std::string& recording) {
  if (share < kMinWorkspaceShare) {
    throw Error(file, "workspace_world holds " + fixed(100 * share, 1) + "% of the valid depth points of " +
                          recording + "'s first frame, placed by T_world_camera (at least " +
                          fixed(100 * kMinWorkspaceShare, 0) + "% needed): is the box in world coordinates " +
                          "and metres, around the bench, and is the pose right?");
  }
}

}  // namespace recal::cli
