#include "recal/geometry/backproject.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/synthetic_scenes.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

Calibration kinect_calibration(double depth_scale_m = 0.001) {
  Calibration calibration;
  calibration.camera = Intrinsics::kinect_v2();
  calibration.depth_scale_m = depth_scale_m;
  return calibration;
}

// Every valid point must project back onto its own pixel through the forward distortion model: this is what
// "distortion handled" means for a user who projects points into the image.
void expect_reprojects_onto_own_pixel(const PointCloud& cloud, const Intrinsics& camera) {
  double worst = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cloud.width + static_cast<std::size_t>(u);
      if (!cloud.valid[i]) continue;
      const Eigen::Vector2d pixel = camera.project(cloud.points[i].cast<double>());
      worst = std::max(worst, (pixel - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 1e-3);  // [px]
}

TEST(Backproject, FrontoParallelPlaneWithKinectDistortion) {
  const Calibration calibration = kinect_calibration();
  const DepthImage depth = testing::render_depth(
      calibration.camera, [](const Eigen::Vector3d&) { return 1.5; }, calibration.depth_scale_m);
  const Backprojector backprojector(calibration);
  PointCloud cloud;
  backprojector.backproject(depth, cloud);
  cloud.check_consistent("test");
  ASSERT_EQ(cloud.width, 512u);
  ASSERT_EQ(cloud.height, 424u);
  EXPECT_EQ(cloud.count_valid(), cloud.size());
  for (const auto& p : cloud.points) ASSERT_NEAR(p.z(), 1.5f, 1e-6f);
  expect_reprojects_onto_own_pixel(cloud, calibration.camera);
  EXPECT_FALSE(cloud.has_intensities());
}

TEST(Backproject, TiltedPlanePointsLieOnThePlane) {
  // 0.05 mm depth units: quantisation moves a point at most 0.025 mm along its ray.
  const Calibration calibration = kinect_calibration(5e-5);
  const Eigen::Vector3d n = Eigen::Vector3d(0.25, -0.4, -1.0).normalized();
  const double d = n.dot(Eigen::Vector3d(0.1, 0.0, 1.8));
  const DepthImage depth = testing::render_depth(
      calibration.camera, [&](const Eigen::Vector3d& ray) { return testing::plane_depth(n, d, ray); },
      calibration.depth_scale_m);
  PointCloud cloud;
  Backprojector(calibration).backproject(depth, cloud);
  std::size_t on_plane = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid[i]) continue;
    EXPECT_LT(std::abs(n.dot(cloud.points[i].cast<double>()) - d), 1e-4) << i;
    ++on_plane;
  }
  EXPECT_EQ(on_plane, cloud.size());  // the plane is in front of every pixel and within 16 bits
  expect_reprojects_onto_own_pixel(cloud, calibration.camera);
}

TEST(Backproject, InvalidCodesAndDepthRangeGiveNanAndInvalid) {
  Calibration calibration = kinect_calibration();
  calibration.invalid_depth_values = {0, 65535, 65526};
  calibration.depth_range_m = std::make_pair(0.5, 4.5);
  DepthImage depth(calibration.camera.width, calibration.camera.height, 1000);
  IrImage ir(calibration.camera.width, calibration.camera.height, 0);
  for (std::size_t i = 0; i < ir.size(); ++i) ir.pixels[i] = static_cast<std::uint16_t>(i % 60000);
  struct Case {
    int u;
    std::uint16_t raw;
    bool valid;
  };
  const Case cases[] = {{0, 0, false},    {1, 65535, false}, {2, 65526, false}, {3, 499, false},
                        {4, 4501, false}, {5, 500, true},    {6, 4500, true},   {7, 2000, true}};
  for (const Case& c : cases) depth.at(c.u, 100) = c.raw;
  const Backprojector backprojector(calibration);
  PointCloud cloud;
  backprojector.backproject(depth, cloud, &ir);
  for (const Case& c : cases) {
    const std::size_t i = depth.index(c.u, 100);
    EXPECT_EQ(cloud.valid[i] != 0, c.valid) << c.raw;
    EXPECT_EQ(cloud.points[i].allFinite(), c.valid) << c.raw;
    if (c.valid) {
      EXPECT_FLOAT_EQ(cloud.points[i].z(), static_cast<float>(c.raw * 0.001));
      EXPECT_EQ(cloud.points[i], (cloud.points[i].z() * backprojector.rays().ray(c.u, 100)).eval());
    }
  }
  EXPECT_EQ(cloud.count_valid(), cloud.size() - 5);
  ASSERT_EQ(cloud.intensities.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(cloud.intensities[i], static_cast<float>(ir.pixels[i]));
}

TEST(Backproject, PerFrameCallReusesStorage) {
  const Calibration calibration = kinect_calibration();
  const Backprojector backprojector(calibration);
  const DepthImage first(512, 424, 1200);
  DepthImage second(512, 424, 1300);
  second.at(10, 10) = 0;
  const IrImage ir(512, 424, 7);
  PointCloud cloud;
  backprojector.backproject(first, cloud, &ir);
  cloud.normals.assign(cloud.size(), Eigen::Vector3f::UnitZ());  // stale attributes must not survive
  const auto* points = cloud.points.data();
  const auto* valid = cloud.valid.data();
  const auto* intensities = cloud.intensities.data();
  backprojector.backproject(second, cloud, &ir);
  EXPECT_EQ(cloud.points.data(), points);
  EXPECT_EQ(cloud.valid.data(), valid);
  EXPECT_EQ(cloud.intensities.data(), intensities);
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_FLOAT_EQ(cloud.points[second.index(20, 20)].z(), 1.3f);
  EXPECT_EQ(cloud.valid[second.index(10, 10)], 0);
  backprojector.backproject(second, cloud);
  EXPECT_FALSE(cloud.has_intensities());
}

TEST(Backproject, WorldFrameMatchesTransformedCameraCloud) {
  Calibration calibration = kinect_calibration();
  calibration.T_world_camera = make_pose_rpy(deg_to_rad(170), deg_to_rad(5), deg_to_rad(-30), {0.2, -0.1, 1.6});
  Frame frame;
  frame.depth = testing::render_depth(calibration.camera, testing::box_on_floor(2.0, 1.4, 0.3, 0.2), 0.001);
  frame.depth.at(5, 5) = 0;
  frame.color = ColorImage(512, 424, Rgb8{1, 2, 3});
  const PointCloud world = backproject(frame, calibration, calibration.T_world_camera);
  const PointCloud expected = transformed(Backprojector(calibration).backproject(frame), calibration.T_world_camera);
  ASSERT_EQ(world.size(), expected.size());
  EXPECT_EQ(world.valid, expected.valid);
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (!expected.valid[i]) {
      EXPECT_FALSE(world.points[i].allFinite());
      continue;
    }
    ASSERT_LT((world.points[i] - expected.points[i]).norm(), 1e-5f) << i;
  }
  ASSERT_EQ(world.colors.size(), world.size());
  EXPECT_EQ(world.colors[100], (Rgb8{1, 2, 3}));
}

TEST(Backproject, RejectsMismatchedSizesAndBadCalibration) {
  const Backprojector backprojector(kinect_calibration());
  PointCloud cloud;
  EXPECT_THROW(backprojector.backproject(DepthImage(640, 480), cloud), Error);
  const IrImage small_ir(10, 10);
  EXPECT_THROW(backprojector.backproject(DepthImage(512, 424), cloud, &small_ir), Error);
  Calibration bad = kinect_calibration();
  bad.depth_scale_m = -1;
  EXPECT_THROW(Backprojector{bad}, Error);
}

}  // namespace
}  // namespace recal
