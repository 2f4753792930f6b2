#pragma once
// Synthetic work cells for the registration tests and benchmarks: oriented boxes seen by a pinhole depth camera,
// ray-cast exactly, with analytic normals (oriented towards the camera) and optional depth noise.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/pose.hpp"

namespace recal::testing {

struct SceneBox {
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Ones();
};

struct Scene {
  std::vector<SceneBox> boxes;
};

inline SceneBox make_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half_size, double yaw_deg = 0) {
  return {make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(yaw_deg), centre), half_size};
}

/// A bench top (z = 0, 2 m x 2 m) alone: a single plane.
inline Scene plane_scene() { return {{make_box({0, 0, -0.01}, {1.0, 1.0, 0.01})}}; }

/// The bench top and one long wall along x at y = 0.4 (its face towards -y is seen, its ends are not): the plane
/// plus one edge, free to slide along x only.
inline Scene plane_and_edge_scene() {
  Scene scene = plane_scene();
  scene.boxes.push_back(make_box({0, 0.5, 0.15}, {1.0, 0.1, 0.15}));
  return scene;
}

/// The bench top with a back panel, a side panel and boxes standing on it at several angles: a full work cell.
inline Scene work_cell_scene() {
  Scene scene = plane_scene();
  scene.boxes.push_back(make_box({0, 0.62, 0.3}, {1.0, 0.02, 0.3}));     // back panel, faces -y
  scene.boxes.push_back(make_box({-0.62, 0, 0.2}, {0.02, 1.0, 0.2}));    // side panel, faces +x
  scene.boxes.push_back(make_box({0.20, 0.10, 0.10}, {0.10, 0.08, 0.10}, 20));
  scene.boxes.push_back(make_box({-0.25, -0.15, 0.06}, {0.06, 0.12, 0.06}, -35));
  scene.boxes.push_back(make_box({0.00, 0.30, 0.15}, {0.05, 0.05, 0.15}, 10));
  scene.boxes.push_back(make_box({-0.20, 0.25, 0.04}, {0.09, 0.05, 0.04}, 55));
  return scene;
}

/// A floor 0.76 m below a 1.2 x 0.8 m table top on four legs, three boxes on the table: a room corner's worth of
/// floor around a table, whose turn about the vertical only the legs and the boxes' sides pin.
inline Scene floor_table_scene() {
  Scene scene;
  scene.boxes.push_back(make_box({0, 0, -0.76}, {2.5, 2.5, 0.01}));  // floor
  scene.boxes.push_back(make_box({0, 0, -0.02}, {0.6, 0.4, 0.02}));  // table top
  for (const double x : {-0.55, 0.55}) {
    for (const double y : {-0.35, 0.35}) scene.boxes.push_back(make_box({x, y, -0.39}, {0.025, 0.025, 0.36}));
  }
  scene.boxes.push_back(make_box({0.15, 0.05, 0.06}, {0.08, 0.06, 0.06}, 20));
  scene.boxes.push_back(make_box({-0.2, -0.1, 0.04}, {0.05, 0.09, 0.04}, -30));
  scene.boxes.push_back(make_box({-0.05, 0.2, 0.1}, {0.04, 0.04, 0.1}, 10));
  return scene;
}

/// Camera pose with z along (target - eye), y pointing "down" (away from `up`), x = y x z.
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitY()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d y = -(up - up.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, y, z;
  T.translation() = eye;
  return T;
}

/// The default camera over the bench: 1.2 m up, looking obliquely down at the centre.
inline Eigen::Isometry3d bench_camera() { return look_at({0.25, -0.55, 1.05}, {0, 0, 0}); }

/// A 512 x 424 ideal pinhole with Kinect v2 focal length, or every `step`-th pixel of it.
inline Intrinsics pinhole_camera(int step = 1) {
  Intrinsics K;
  K.width = 512;
  K.height = 424;
  K.fx = K.fy = 365.5;
  K.cx = 255.5;
  K.cy = 211.5;
  if (step > 1) {
    K.width = (K.width + step - 1) / step;
    K.height = (K.height + step - 1) / step;
    K.fx /= step;
    K.fy /= step;
    K.cx /= step;
    K.cy /= step;
  }
  return K;
}

/// Ray-casts `scene` from T_world_camera through K (with its distortion): an organized cloud in the camera frame
/// with normals; pixels that see nothing are invalid. `noise_m` adds Gaussian noise along each ray (seeded).
/// Compiled in the support library, so that the sanitizer build's unoptimised test code does not spend its minutes
/// here.
PointCloud render(const Scene& scene, const Intrinsics& K, const Eigen::Isometry3d& T_world_camera,
                  double noise_m = 0.0, unsigned seed = 1);

/// A random rigid motion with the given translation [m] and rotation [deg] magnitudes (seeded).
inline Eigen::Isometry3d random_motion(double translation_m, double rotation_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  const Eigen::Vector3d direction = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  return make_pose(axis, deg_to_rad(rotation_deg), translation_m * direction);
}

}  // namespace recal::testing
