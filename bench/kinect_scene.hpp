#pragma once
// A Kinect-v2-like benchmark frame: a camera 1.2 m above a workbench, looking down at it at ~50 degrees, with boxes
// on the bench, the floor and a back wall behind it. Ray-cast through Intrinsics::kinect_v2() (with its
// distortion), 1 mm depth units, Gaussian depth noise and a few dropped pixels, all seeded: every pixel of the
// 512x424 grid sees a surface, so the cloud has the study's full-frame size (~217k points).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"
#include "recal/core/pose.hpp"
#include "recal/core/ray_table.hpp"

namespace recal::bench {

struct KinectScene {
  Calibration calibration;
  DepthImage depth;
  IrImage ir;
};

// Distance along `direction` from `origin` to the axis-aligned box [lo, hi] (slab method), or infinity.
inline double ray_box(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi) {
  double t_near = 0, t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(direction[a]) < 1e-12) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (lo[a] - origin[a]) / direction[a], t1 = (hi[a] - origin[a]) / direction[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return std::numeric_limits<double>::infinity();
  }
  return t_near;
}

inline KinectScene make_kinect_scene(unsigned seed = 7) {
  KinectScene scene;
  Calibration& calibration = scene.calibration;
  calibration.camera = Intrinsics::kinect_v2();
  calibration.depth_scale_m = 0.001;
  calibration.depth_range_m = std::make_pair(0.5, 4.5);
  // World: z up, bench top at z = 0. Camera at (0, -0.9, 1.2) looking at the bench centre.
  const Eigen::Vector3d eye(0, -0.9, 1.2), target(0, 0, 0);
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d R;
  R << right, down, forward;  // camera x right, y down, z forward, in world coordinates
  calibration.T_world_camera.linear() = R;
  calibration.T_world_camera.translation() = eye;
  calibration.workspace_world = AlignedBox{Eigen::Vector3d(-0.8, -0.4, -0.05), Eigen::Vector3d(0.8, 0.4, 0.5)};

  struct Box {
    Eigen::Vector3d lo, hi;
    std::uint16_t ir;
  };
  const std::vector<Box> boxes = {
      {{-0.8, -0.4, -0.04}, {0.8, 0.4, 0.0}, 900},     // bench top
      {{-5, -5, -0.95}, {5, 5, -0.9}, 400},            // floor
      {{-5, 1.5, -0.9}, {5, 1.6, 2.5}, 300},           // back wall
      {{-0.5, -0.2, 0.0}, {-0.25, 0.1, 0.15}, 1500},   // boxes on the bench
      {{0.05, -0.3, 0.0}, {0.2, -0.1, 0.3}, 2000},
      {{0.35, 0.0, 0.0}, {0.7, 0.3, 0.08}, 1200},
  };
  const RayTable rays(calibration.camera);
  const int w = calibration.camera.width, h = calibration.camera.height;
  scene.depth = DepthImage(w, h, 0);
  scene.ir = IrImage(w, h, 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray_camera = rays.ray(u, v).cast<double>();  // z = 1
      const Eigen::Vector3d direction = R * ray_camera;
      double best = std::numeric_limits<double>::infinity();
      std::uint16_t ir = 0;
      for (const Box& box : boxes) {
        const double t = ray_box(eye, direction, box.lo, box.hi);
        if (t < best) {
          best = t;
          ir = box.ir;
        }
      }
      if (!std::isfinite(best)) continue;
      // Kinect v2 noise grows with depth: ~1 mm at 1 m, ~3 mm at 3 m.
      const double z = best + noise(rng) * 0.001 * best;
      const bool dropped = unit(rng) < 0.002;  // flying pixels and dropouts, reported as 0
      scene.depth.at(u, v) = dropped ? 0 : static_cast<std::uint16_t>(std::lround(z * 1000.0));
      scene.ir.at(u, v) = static_cast<std::uint16_t>(ir + static_cast<int>(noise(rng) * 20.0 + 20.0));
    }
  }
  return scene;
}

}  // namespace recal::bench
