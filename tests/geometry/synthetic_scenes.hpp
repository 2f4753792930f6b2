#pragma once
// Analytic test scenes: exact depth images and organized clouds of planes and a box on a floor, seen by a
// camera at the origin looking along +z.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <limits>

#include "recal/core/image.hpp"
#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/ray_table.hpp"

namespace recal::testing {

/// z [m] of the surface hit by the ray (x/z, y/z, 1), or NaN for a miss.
using DepthOfRay = std::function<double(const Eigen::Vector3d& ray)>;

/// Depth of the plane n . p = d along the ray; NaN when the ray is parallel to it or hits it behind the camera.
inline double plane_depth(const Eigen::Vector3d& n, double d, const Eigen::Vector3d& ray) {
  const double denom = n.dot(ray);
  if (std::abs(denom) < 1e-12) return std::numeric_limits<double>::quiet_NaN();
  const double z = d / denom;
  return z > 0 ? z : std::numeric_limits<double>::quiet_NaN();
}

/// A floor at z = floor_z and a box whose top at z = top_z covers |x| <= half_x, |y| <= half_y. With the camera
/// centre inside the footprint, the box's sides are hidden.
inline DepthOfRay box_on_floor(double floor_z, double top_z, double half_x, double half_y) {
  return [=](const Eigen::Vector3d& ray) {
    const Eigen::Vector3d top = top_z * ray;
    return (std::abs(top.x()) <= half_x && std::abs(top.y()) <= half_y) ? top_z : floor_z;
  };
}

/// Raw depth image of the scene (units of depth_scale_m, rounded); rays through exact undistortion of each pixel
/// centre. Misses and depths beyond 16 bits become 0.
inline DepthImage render_depth(const Intrinsics& camera, const DepthOfRay& depth_of_ray, double depth_scale_m) {
  DepthImage image(camera.width, camera.height, 0);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double z = depth_of_ray(camera.unproject(Eigen::Vector2d(u, v)));
      const double raw = std::round(z / depth_scale_m);
      if (std::isfinite(raw) && raw > 0 && raw < 65535) image.at(u, v) = static_cast<std::uint16_t>(raw);
    }
  }
  return image;
}

/// Organized cloud of the scene without quantisation: p = z * ray from the camera's ray table.
inline PointCloud render_cloud(const Intrinsics& camera, const DepthOfRay& depth_of_ray) {
  const RayTable rays(camera);
  PointCloud cloud;
  cloud.width = static_cast<std::size_t>(camera.width);
  cloud.height = static_cast<std::size_t>(camera.height);
  cloud.points.resize(cloud.width * cloud.height);
  cloud.valid.resize(cloud.points.size());
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3f ray = rays.ray(u, v);
      const double z = depth_of_ray(ray.cast<double>());
      const std::size_t i = static_cast<std::size_t>(v) * cloud.width + static_cast<std::size_t>(u);
      cloud.valid[i] = std::isfinite(z) ? 1 : 0;
      cloud.points[i] = std::isfinite(z) ? Eigen::Vector3f(static_cast<float>(z) * ray)
                                         : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    }
  }
  return cloud;
}

/// A small camera for fast tests: 64x48, Kinect-v2-like focal length and distortion.
inline Intrinsics small_camera() {
  Intrinsics k = Intrinsics::kinect_v2();
  k.width = 64;
  k.height = 48;
  k.fx = k.fy = 50.0;
  k.cx = 31.5;
  k.cy = 23.5;
  return k;
}

}  // namespace recal::testing
