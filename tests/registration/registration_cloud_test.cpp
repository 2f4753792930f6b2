// The loop's view of the clouds: centring, layouts, usable points, derived covariances, and the centred frames.
#include <gtest/gtest.h>

#include <limits>

#include "recal/core/error.hpp"
#include "recal/registration/engine/registration_problem.hpp"

namespace recal {
namespace {

PointCloud far_cloud() {
  PointCloud c;
  c.push_back(Eigen::Vector3f(1000.0f, 2000.0f, 3.0f));
  c.push_back(Eigen::Vector3f(1000.5f, 2000.0f, 3.0f));
  c.push_back(Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));  // unusable
  c.push_back(Eigen::Vector3f(1000.0f, 2000.5f, 3.5f));
  c.normals = {Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ(),
               Eigen::Vector3f(0, 0, 2)};  // not unit: normalised on the way in
  return c;
}

TEST(RegistrationCloud, CentresInDoubleAndDropsUnusablePoints) {
  const PointCloud cloud = far_cloud();
  const Eigen::Vector3d centre(1000.25, 2000.25, 3.25);
  const RegistrationCloud rc(cloud, centre, {true, false}, RegistrationCloud::Layout::kCompact, "test");
  ASSERT_EQ(rc.size(), 3u);
  EXPECT_EQ(rc.source_index, (std::vector<std::uint32_t>{0, 1, 3}));
  EXPECT_FLOAT_EQ(rc.x[0], -0.25f);
  EXPECT_FLOAT_EQ(rc.y[2], 0.25f);
  EXPECT_FLOAT_EQ(static_cast<float>(rc.normal(2).z()), 1.0f);
  ASSERT_EQ(rc.planes.size(), 16u);               // three rows and the zero row
  EXPECT_FLOAT_EQ(rc.planes[4 * 2 + 3], 0.25f);  // d = n . p of the centred point
  EXPECT_EQ(rc.planes[12] + rc.planes[13] + rc.planes[14] + rc.planes[15], 0.0f);
}

TEST(RegistrationCloud, TheGridLayoutKeepsEveryPixel) {
  PointCloud cloud = far_cloud();
  cloud.width = 2;
  cloud.height = 2;
  cloud.valid = {1, 1, 0, 0};  // the last point is valid data but masked out
  const RegistrationCloud rc(cloud, Eigen::Vector3d::Zero(), {}, RegistrationCloud::Layout::kGrid, "test");
  ASSERT_EQ(rc.size(), 4u);
  EXPECT_TRUE(rc.grid());
  EXPECT_EQ(rc.count_usable(), 2u);
  EXPECT_FALSE(rc.usable(2));
  EXPECT_FALSE(rc.usable(3));
  EXPECT_THROW(RegistrationCloud(far_cloud(), Eigen::Vector3d::Zero(), {}, RegistrationCloud::Layout::kGrid, "t"),
               Error);
}

TEST(RegistrationCloud, CovariancesFromNormalsAreSegalsPlaneDiscs) {
  const RegistrationCloud rc(far_cloud(), Eigen::Vector3d::Zero(), {false, true}, RegistrationCloud::Layout::kCompact,
                             "test", 1e-3f);
  const Eigen::Matrix3d C = rc.covariance(0);
  EXPECT_NEAR(C(2, 2), 1e-3, 1e-7);  // stored in float
  EXPECT_NEAR(C(0, 0), 1.0, 1e-9);
  EXPECT_NEAR(C(1, 1), 1.0, 1e-9);
  EXPECT_NEAR(C(0, 2), 0.0, 1e-9);
}

TEST(RegistrationCloud, MissingAttributesAreAClearError) {
  PointCloud cloud = far_cloud();
  cloud.normals.clear();
  try {
    RegistrationCloud(cloud, Eigen::Vector3d::Zero(), {true, false}, RegistrationCloud::Layout::kCompact,
                      "target cloud");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("target cloud"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("normals"), std::string::npos);
  }
}

TEST(RegistrationProblem, CentredPosesRoundTripAndPerturbationsMatch) {
  PointCloud source = far_cloud(), target = far_cloud();
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  const Eigen::Isometry3d T = make_pose_rpy(0.1, 0.2, -0.3, Eigen::Vector3d(1, -2, 0.5));
  EXPECT_TRUE(problem.from_centred(problem.to_centred(T)).isApprox(T, 1e-12));
  // exp(xi') applied to the centred pose is exp(A xi') applied to T_target_source.
  Vector6d xi;
  xi << 1e-3, -2e-3, 0.5e-3, 1e-3, 2e-3, -1e-3;
  const Eigen::Isometry3d via_centred = problem.from_centred(se3_exp(xi) * problem.to_centred(T));
  const Eigen::Isometry3d via_target = se3_exp(problem.centred_to_target_tangent() * xi) * T;
  EXPECT_LT((via_centred.matrix() - via_target.matrix()).cwiseAbs().maxCoeff(), 1e-4);  // first order in |xi|
  EXPECT_GT(problem.length_scale_m(), 0.2);
}

}  // namespace
}  // namespace recal
