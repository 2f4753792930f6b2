#include <gtest/gtest.h>

#include <limits>

#include "recal/core/calibration.hpp"
#include "recal/core/error.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

TEST(PointCloud, SelectKeepsAttributesInOrder) {
  PointCloud c;
  for (int i = 0; i < 5; ++i) {
    c.push_back(Eigen::Vector3f(static_cast<float>(i), 0, 0));
    c.intensities.push_back(static_cast<float>(10 * i));
  }
  const PointCloud s = select(c, {4, 1});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.points[0].x(), 4.0f);
  EXPECT_EQ(s.intensities[1], 10.0f);
  EXPECT_EQ(s.width, 2u);
  EXPECT_FALSE(s.organized());
}

TEST(PointCloud, DropInvalidUsesTheMask) {
  PointCloud c;
  c.width = 2;
  c.height = 2;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points = {{1, 1, 1}, {nan, nan, nan}, {2, 2, 2}, {nan, nan, nan}};
  c.valid = {1, 0, 1, 0};
  EXPECT_NO_THROW(c.check_consistent("test"));
  EXPECT_EQ(c.count_valid(), 2u);
  const PointCloud d = drop_invalid(c);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.points[1].x(), 2.0f);
}

TEST(PointCloud, ConsistencyCheckNamesTheProblem) {
  PointCloud c;
  c.push_back({0, 0, 0});
  c.normals.push_back({0, 0, 1});
  c.normals.push_back({0, 0, 1});
  try {
    c.check_consistent("cloud.pcd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cloud.pcd: normals"), std::string::npos);
  }
}

TEST(PointCloud, TransformRotatesNormalsAndCovariances) {
  PointCloud c;
  c.push_back({1, 0, 0});
  c.normals.push_back({1, 0, 0});
  Eigen::Matrix3f C = Eigen::Matrix3f::Zero();
  C(0, 0) = 1;
  c.covariances.push_back(C);
  const Eigen::Isometry3d T = make_pose(Eigen::Vector3d::UnitZ(), kPi / 2, Eigen::Vector3d(0, 0, 1));
  transform_in_place(c, T);
  EXPECT_TRUE(c.points[0].isApprox(Eigen::Vector3f(0, 1, 1), 1e-6f));
  EXPECT_TRUE(c.normals[0].isApprox(Eigen::Vector3f(0, 1, 0), 1e-6f));
  EXPECT_NEAR(c.covariances[0](1, 1), 1.0f, 1e-6f);
}

TEST(Calibration, ValidDepthHonoursCodesAndRange) {
  Calibration cal;
  cal.camera = Intrinsics::kinect_v2();
  cal.depth_range_m = std::make_pair(0.5, 4.5);
  EXPECT_FALSE(cal.is_valid_depth(0));
  EXPECT_FALSE(cal.is_valid_depth(65535));
  EXPECT_FALSE(cal.is_valid_depth(400));
  EXPECT_FALSE(cal.is_valid_depth(4600));
  EXPECT_TRUE(cal.is_valid_depth(1500));
  EXPECT_NO_THROW(cal.validate("calibration.json"));
  cal.depth_scale_m = -1;
  EXPECT_THROW(cal.validate("calibration.json"), Error);
}

}  // namespace
}  // namespace recal
