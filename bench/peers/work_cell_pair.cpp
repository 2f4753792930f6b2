#include "work_cell_pair.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../kinect_scene.hpp"
#include "recal/core/pose.hpp"
#include "recal/core/ray_table.hpp"
#include "recal/geometry/backproject.hpp"

namespace recal::peers {
namespace {

struct SceneBox {
  Eigen::Isometry3d T_world_box;
  Eigen::Vector3d half_size_m;
};

SceneBox box_at(double x, double y, double z_bottom, const Eigen::Vector3d& size_m, double yaw_deg) {
  SceneBox box;
  box.T_world_box = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(yaw_deg),
                              Eigen::Vector3d(x, y, z_bottom + size_m.z() / 2));
  box.half_size_m = size_m / 2;
  return box;
}

std::vector<SceneBox> work_cell() {
  return {
      box_at(0, 0, -0.04, {1.6, 0.8, 0.04}, 0),               // bench top, upper face at z = 0
      box_at(0, 0, -0.95, {10, 10, 0.05}, 0),                 // floor
      box_at(0, 1.6, -0.9, {10, 0.1, 3.4}, 0),                // back wall
      box_at(-0.42, -0.05, 0, {0.24, 0.30, 0.15}, 15),        // boxes on the bench, each turned differently
      box_at(0.10, -0.18, 0, {0.14, 0.20, 0.28}, -30),
      box_at(0.50, 0.15, 0, {0.34, 0.28, 0.08}, 40),
      box_at(-0.05, 0.25, 0, {0.10, 0.10, 0.20}, 5),
      box_at(0.55, -0.25, 0, {0.18, 0.12, 0.05}, -60),
  };
}

// Distance along the world ray (origin, direction) to the nearest box surface, or infinity.
double cast(const std::vector<SceneBox>& boxes, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  double best = std::numeric_limits<double>::infinity();
  for (const SceneBox& box : boxes) {
    const Eigen::Isometry3d T_box_world = box.T_world_box.inverse();
    const double t = bench::ray_box(T_box_world * origin, T_box_world.linear() * direction, -box.half_size_m,
                                    box.half_size_m);
    if (t > 0 && t < best) best = t;
  }
  return best;
}

DepthImage render_depth(const std::vector<SceneBox>& boxes, const Calibration& calibration,
                        const Eigen::Isometry3d& T_world_camera, unsigned seed) {
  const RayTable rays(calibration.camera);
  const int w = calibration.camera.width, h = calibration.camera.height;
  DepthImage depth(w, h, 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // The ray table holds (x/z, y/z, 1): the distance t along it is the depth z itself.
      const Eigen::Vector3d ray = rays.ray(u, v).cast<double>();
      const double z = cast(boxes, T_world_camera.translation(), T_world_camera.linear() * ray);
      if (!std::isfinite(z)) continue;
      const double measured = z * (1.0 + 0.001 * noise(rng));  // Kinect v2: ~1 mm at 1 m
      if (unit(rng) < 0.002) continue;                         // dropouts, reported as 0
      depth.at(u, v) = static_cast<std::uint16_t>(std::lround(measured / calibration.depth_scale_m));
    }
  }
  return depth;
}

}  // namespace

WorkCellPair make_work_cell_pair(const Eigen::Isometry3d& bump, unsigned seed) {
  WorkCellPair pair;
  Calibration& calibration = pair.calibration;
  calibration.camera = Intrinsics::kinect_v2();
  calibration.depth_scale_m = 0.001;
  calibration.depth_range_m = std::make_pair(0.5, 4.5);
  // Camera 1.2 m above the bench, 0.9 m in front of it, looking at the bench centre (x right, y down, z forward).
  const Eigen::Vector3d eye(0.1, -0.9, 1.2);
  const Eigen::Vector3d forward = (Eigen::Vector3d(0, 0.1, 0) - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  calibration.T_world_camera.linear() << right, forward.cross(right), forward;
  calibration.T_world_camera.translation() = eye;
  pair.T_reference_moved = bump;

  const std::vector<SceneBox> boxes = work_cell();
  const Backprojector backprojector(calibration);
  backprojector.backproject(render_depth(boxes, calibration, calibration.T_world_camera, seed), pair.reference);
  backprojector.backproject(render_depth(boxes, calibration, calibration.T_world_camera * bump, seed + 1),
                            pair.moved);
  return pair;
}

}  // namespace recal::peers
