#include "synthetic_scene.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "recal/core/pose.hpp"

namespace recal::testing {

cv::Mat procedural_texture(int size, std::uint64_t seed) {
  cv::Mat texture(size, size, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(seed);
  for (int i = 0; i < size * size / 300; ++i) {
    const cv::Point c(rng.uniform(0, size), rng.uniform(0, size));
    const cv::Scalar grey(rng.uniform(0, 256));
    switch (rng.uniform(0, 3)) {
      case 0:
        cv::circle(texture, c, rng.uniform(2, size / 25), grey, cv::FILLED, cv::LINE_AA);
        break;
      case 1:
        cv::rectangle(texture, cv::Rect(c.x, c.y, rng.uniform(3, size / 15), rng.uniform(3, size / 15)), grey,
                      cv::FILLED);
        break;
      default:
        cv::line(texture, c, c + cv::Point(rng.uniform(-size / 10, size / 10), rng.uniform(-size / 10, size / 10)),
                 grey, rng.uniform(1, 4), cv::LINE_AA);
    }
  }
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 0.8);
  return texture;
}

std::vector<TexturedPlane> work_cell() {
  TexturedPlane bench;
  bench.texture = procedural_texture(1024, 21);
  bench.origin = Eigen::Vector3d(-0.8, -0.5, 0.0);
  bench.texel_m = 1.6 / 1024;
  TexturedPlane wall;
  wall.texture = procedural_texture(1024, 22);
  wall.origin = Eigen::Vector3d(-1.5, 0.6, -0.5);
  wall.axis_u = Eigen::Vector3d::UnitX();
  wall.axis_v = Eigen::Vector3d::UnitZ();
  wall.texel_m = 3.0 / 1024;
  return {bench, wall};
}

Calibration work_cell_calibration(const Eigen::Isometry3d& T_world_camera) {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.camera.distortion = Distortion{};
  c.depth_scale_m = 0.001;
  c.invalid_depth_values = {0, 65535};
  c.depth_range_m = std::make_pair(0.5, 4.5);
  c.T_world_camera = T_world_camera;
  return c;
}

Eigen::Isometry3d overhead_camera() {
  // 1.3 m above the bench, 0.6 m in front of it, looking at its centre: camera z along (0, 0.6, -1.3), x along world x.
  const Eigen::Vector3d eye(0.0, -0.6, 1.3), target(0.0, 0.1, 0.0);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = z.cross(x).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

namespace {

double sample(const cv::Mat& texture, double a, double b) {
  // Bilinear, tiled.
  const int n = texture.cols, m = texture.rows;
  a = std::fmod(a, n);
  b = std::fmod(b, m);
  if (a < 0) a += n;
  if (b < 0) b += m;
  const int a0 = static_cast<int>(a), b0 = static_cast<int>(b);
  const double fa = a - a0, fb = b - b0;
  auto at = [&](int u, int v) { return static_cast<double>(texture.at<std::uint8_t>(v % m, u % n)); };
  return (1 - fb) * ((1 - fa) * at(a0, b0) + fa * at(a0 + 1, b0)) + fb * ((1 - fa) * at(a0, b0 + 1) + fa * at(a0 + 1, b0 + 1));
}

}  // namespace

Frame render(const std::vector<TexturedPlane>& planes, const Calibration& calibration,
             const Eigen::Isometry3d& T_world_camera, std::uint64_t seed, double depth_noise_mm, double ir_noise) {
  const Intrinsics& K = calibration.camera;
  Frame frame;
  frame.depth = DepthImage(K.width, K.height, 0);
  frame.ir = IrImage(K.width, K.height, 0);
  cv::RNG rng(seed);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d c = T_world_camera.translation();
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray_camera = K.unproject(Eigen::Vector2d(u, v));  // z = 1
      const Eigen::Vector3d dir = R * ray_camera;
      double best_t = std::numeric_limits<double>::infinity(), albedo = 0;
      for (const TexturedPlane& plane : planes) {
        const Eigen::Vector3d n = plane.axis_u.cross(plane.axis_v);
        const double denom = n.dot(dir);
        if (std::abs(denom) < 1e-9) continue;
        const double t = n.dot(plane.origin - c) / denom;
        if (t <= 0 || t >= best_t) continue;
        const Eigen::Vector3d hit = c + t * dir - plane.origin;
        best_t = t;
        albedo = sample(plane.texture, hit.dot(plane.axis_u) / plane.texel_m, hit.dot(plane.axis_v) / plane.texel_m);
      }
      if (!std::isfinite(best_t)) continue;
      const double z = best_t;  // the ray has unit z in the camera frame: t is the depth
      const double depth_mm = z * 1000.0 + (depth_noise_mm > 0 ? rng.gaussian(depth_noise_mm) : 0.0);
      frame.depth.at(u, v) = static_cast<std::uint16_t>(std::clamp(std::lround(depth_mm), 0L, 65534L));
      const double amplitude = 9000.0 * (albedo + 10.0) / 255.0 / (z * z);
      frame.ir->at(u, v) = cv::saturate_cast<std::uint16_t>(amplitude * (1.0 + rng.gaussian(ir_noise)));
    }
  }
  return frame;
}

}  // namespace recal::testing
