#include "support/box_scenes.hpp"

namespace recal::testing {

PointCloud render(const Scene& scene, const Intrinsics& K, const Eigen::Isometry3d& T_world_camera, double noise_m,
                  unsigned seed) {
  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(n, Eigen::Vector3f::Constant(nan));
  cloud.normals.assign(n, Eigen::Vector3f::Constant(nan));
  cloud.valid.assign(n, 0);
  cloud.width = static_cast<std::size_t>(K.width);
  cloud.height = static_cast<std::size_t>(K.height);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m > 0 ? noise_m : 1.0);
  // Each box's frame and the camera centre in it, once: only the ray changes from pixel to pixel.
  struct BoxFrame {
    Eigen::Matrix3d R_box_world;
    Eigen::Vector3d camera_in_box;
  };
  std::vector<BoxFrame> frames;
  for (const SceneBox& box : scene.boxes) {
    const Eigen::Isometry3d T_box_world = box.T_world_box.inverse();
    frames.push_back({T_box_world.linear(), T_box_world * T_world_camera.translation()});
  }
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      // Through the lens model (exactly the pinhole ray without distortion), so a distorted camera's pixels see
      // what a real one's would.
      const Eigen::Vector3d ray = K.unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector3d d_world = T_world_camera.linear() * ray;
      double best_t = std::numeric_limits<double>::infinity();
      Eigen::Vector3d best_normal = Eigen::Vector3d::Zero();
      for (std::size_t b = 0; b < scene.boxes.size(); ++b) {
        const SceneBox& box = scene.boxes[b];
        const Eigen::Vector3d& o = frames[b].camera_in_box;
        const Eigen::Vector3d d = frames[b].R_box_world * d_world;
        // Slab test: the ray enters the box where it has crossed the near plane of all three axes.
        double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
        int axis = -1;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(d(a)) < 1e-15) {
            if (std::abs(o(a)) > box.half_size_m(a)) t_near = std::numeric_limits<double>::infinity();
            continue;
          }
          double t1 = (-box.half_size_m(a) - o(a)) / d(a), t2 = (box.half_size_m(a) - o(a)) / d(a);
          if (t1 > t2) std::swap(t1, t2);
          if (t1 > t_near) {
            t_near = t1;
            axis = a;
          }
          t_far = std::min(t_far, t2);
        }
        if (axis < 0 || t_near > t_far || t_near <= 0 || t_near >= best_t) continue;
        best_t = t_near;
        Eigen::Vector3d normal_box = Eigen::Vector3d::Zero();
        normal_box(axis) = d(axis) > 0 ? -1.0 : 1.0;
        best_normal = T_world_camera.linear().transpose() * (box.T_world_box.linear() * normal_box);
      }
      if (!std::isfinite(best_t)) continue;
      double depth = best_t;  // ray has z = 1, so t is the depth
      if (noise_m > 0) depth += noise(rng);
      const std::size_t i = static_cast<std::size_t>(v) * cloud.width + static_cast<std::size_t>(u);
      cloud.points[i] = (depth * ray).cast<float>();
      cloud.normals[i] = best_normal.cast<float>();
      cloud.valid[i] = 1;
    }
  }
  return cloud;
}

}  // namespace recal::testing
