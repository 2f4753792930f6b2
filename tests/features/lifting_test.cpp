#include "recal/features/lifting.hpp"

#include <gtest/gtest.h>

#include "recal/core/error.hpp"

namespace recal {
namespace {

Calibration test_calibration() {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.depth_scale_m = 0.001;
  c.invalid_depth_values = {0, 65535};
  c.depth_range_m = std::make_pair(0.5, 4.5);
  return c;
}

DepthImage plane_depth(const Calibration& c, std::uint16_t raw) {
  return DepthImage(c.camera.width, c.camera.height, raw);
}

TEST(Lifting, PointIsTheMedianDepthAlongTheSubPixelRay) {
  const Calibration c = test_calibration();
  DepthImage depth = plane_depth(c, 1500);
  // Around (100, 80): depths 1490..1515 (spread 25 mm, under the 30 mm limit).
  const std::uint16_t window[9] = {1490, 1495, 1500, 1505, 1510, 1498, 1502, 1499, 1515};
  for (int i = 0; i < 9; ++i) depth.at(99 + i % 3, 79 + i / 3) = window[i];
  const KeypointLifter lifter(c);
  Eigen::Vector3d p;
  const cv::Point2f pixel(100.3f, 79.8f);
  ASSERT_EQ(lifter.lift_one(depth, pixel, p), LiftStatus::kLifted);
  EXPECT_NEAR(p.z(), 1.500, 1e-9);
  const Eigen::Vector3d ray = lifter.rays().ray_bilinear(pixel.x, pixel.y).cast<double>();
  EXPECT_NEAR((p - 1.5 * ray).norm(), 0.0, 1e-9);
  // The ray is the camera's: projecting the point gives back the keypoint.
  const Eigen::Vector2d back = c.camera.project(p);
  EXPECT_NEAR(back.x(), pixel.x, 0.02);
  EXPECT_NEAR(back.y(), pixel.y, 0.02);
}

TEST(Lifting, EvenCountMedianAveragesTheMiddleTwo) {
  const Calibration c = test_calibration();
  DepthImage depth = plane_depth(c, 0);  // all invalid ...
  const std::uint16_t valid[6] = {1000, 1004, 1008, 1010, 1012, 1020};
  for (int i = 0; i < 6; ++i) depth.at(199 + i % 3, 99 + i / 3) = valid[i];  // ... but six
  LiftOptions options;
  options.min_valid = 6;
  Eigen::Vector3d p;
  ASSERT_EQ(KeypointLifter(c, options).lift_one(depth, cv::Point2f(200, 100), p), LiftStatus::kLifted);
  EXPECT_NEAR(p.z(), 1.009, 1e-9);
  options.min_valid = 7;
  EXPECT_EQ(KeypointLifter(c, options).lift_one(depth, cv::Point2f(200, 100), p), LiftStatus::kTooFewDepths);
}

TEST(Lifting, RejectsDiscontinuitiesInvalidCodesAndOutsidePoints) {
  Calibration c = test_calibration();
  DepthImage depth = plane_depth(c, 1200);
  // An object edge: left column at 1.2 m, the rest at 2.0 m.
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 300; u < depth.width; ++u) depth.at(u, v) = 2000;
  }
  const KeypointLifter lifter(c);
  Eigen::Vector3d p;
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(300, 100), p), LiftStatus::kDiscontinuity);
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(296, 100), p), LiftStatus::kLifted);
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(-3, 100), p), LiftStatus::kOutside);
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(100, 1e9f), p), LiftStatus::kOutside);
  // Invalid codes and out-of-range values do not count as measurements.
  for (int i = 0; i < 9; ++i) depth.at(49 + i % 3, 49 + i / 3) = i < 3 ? 1500 : (i < 6 ? 65535 : 4800);
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(50, 50), p), LiftStatus::kTooFewDepths);
  // Image corners have a partial window: 4 depths.
  LiftOptions four;
  four.min_valid = 4;
  EXPECT_EQ(KeypointLifter(c, four).lift_one(depth, cv::Point2f(0, 0), p), LiftStatus::kLifted);
  EXPECT_EQ(lifter.lift_one(depth, cv::Point2f(0, 0), p), LiftStatus::kTooFewDepths);
}

TEST(Lifting, BatchKeepsTheIndexOfEveryLiftedKeypoint) {
  const Calibration c = test_calibration();
  DepthImage depth = plane_depth(c, 1800);
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 10; ++u) depth.at(100 + u, 100 + v) = 0;
  }
  const KeypointLifter lifter(c);
  const LiftedKeypoints lifted =
      lifter.lift(depth, std::vector<cv::Point2f>{{50, 50}, {105, 105}, {600, 10}, {200.5f, 300.25f}});
  ASSERT_EQ(lifted.size(), 2u);
  EXPECT_EQ(lifted.source_index, (std::vector<int>{0, 3}));
  EXPECT_EQ(lifted.status[1], LiftStatus::kTooFewDepths);
  EXPECT_EQ(lifted.status[2], LiftStatus::kOutside);
  EXPECT_EQ(lifted.too_few_depths, 1);
  EXPECT_EQ(lifted.outside, 1);
  EXPECT_NEAR(lifted.points[1].z(), 1.8, 1e-9);
  std::vector<cv::KeyPoint> keypoints = {cv::KeyPoint(50, 50, 7)};
  EXPECT_EQ(lifter.lift(depth, keypoints).size(), 1u);
  EXPECT_THROW(lifter.lift(DepthImage(10, 10), keypoints), Error);
}

TEST(Lifting, DepthScaleAndDistortionFromTheCalibration) {
  Calibration c = test_calibration();
  c.depth_scale_m = 0.0002;  // TUM-style 1/5000 m
  c.depth_range_m.reset();
  c.camera.distortion.k1 = 0.09;
  c.camera.distortion.k2 = -0.27;
  const DepthImage depth = plane_depth(c, 7500);
  const KeypointLifter lifter(c);
  Eigen::Vector3d p;
  const cv::Point2f corner(20.5f, 30.25f);
  ASSERT_EQ(lifter.lift_one(depth, corner, p), LiftStatus::kLifted);
  EXPECT_NEAR(p.z(), 1.5, 1e-9);
  const Eigen::Vector2d back = c.camera.project(p);
  EXPECT_NEAR(back.x(), corner.x, 0.05);
  EXPECT_NEAR(back.y(), corner.y, 0.05);
  LiftOptions bad;
  bad.min_valid = 0;
  EXPECT_THROW(KeypointLifter(c, bad), Error);
  Calibration broken = c;
  broken.camera.fx = -1;
  EXPECT_THROW(KeypointLifter{broken}, Error);
}

}  // namespace
}  // namespace recal
