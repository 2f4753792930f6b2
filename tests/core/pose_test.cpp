#include <gtest/gtest.h>

#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

TEST(Pose, Se3ExpLogRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Vector6d xi;
    for (int j = 0; j < 6; ++j) xi[j] = u(rng) * (j < 3 ? 1.5 : 2.0);
    const Eigen::Isometry3d T = se3_exp(xi);
    EXPECT_TRUE(is_rigid(T.matrix(), 1e-9));
    EXPECT_LT((se3_log(T) - xi).norm(), 1e-9);
  }
}

TEST(Pose, Se3ExpOfPureTranslationIsTranslation) {
  Vector6d xi = Vector6d::Zero();
  xi.tail<3>() << 0.1, -0.2, 0.3;
  EXPECT_TRUE(se3_exp(xi).translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
}

TEST(Pose, So3LogNearPi) {
  const Eigen::Vector3d w = Eigen::Vector3d(1, 2, 3).normalized() * (kPi - 1e-9);
  EXPECT_LT((so3_log(so3_exp(w)) - w).norm(), 1e-6);
}

TEST(Pose, DistancesInRadiansAndMetres) {
  const Eigen::Isometry3d a = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(10), Eigen::Vector3d(1, 0, 0));
  const Eigen::Isometry3d b = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(12.5), Eigen::Vector3d(1, 0.003, 0));
  EXPECT_NEAR(rad_to_deg(rotation_distance_rad(a, b)), 2.5, 1e-9);
  EXPECT_NEAR(translation_distance_m(a, b), 0.003, 1e-12);
  // Small angles must not collapse to zero (acos would lose them).
  const Eigen::Isometry3d tiny = make_pose(Eigen::Vector3d::UnitX(), 1e-7, Eigen::Vector3d::Zero());
  EXPECT_NEAR(rotation_angle_rad(tiny), 1e-7, 1e-12);
}

TEST(Pose, RigidityCheck) {
  Eigen::Matrix4d M = make_pose_rpy(0.1, 0.2, 0.3, Eigen::Vector3d(1, 2, 3)).matrix();
  EXPECT_TRUE(is_rigid(M));
  Eigen::Matrix4d scaled = M;
  scaled.topLeftCorner<3, 3>() *= 1.001;
  EXPECT_FALSE(is_rigid(scaled));
  Eigen::Matrix4d reflected = M;
  reflected.col(0) *= -1;
  EXPECT_FALSE(is_rigid(reflected));
  Eigen::Matrix4d bad_row = M;
  bad_row(3, 0) = 0.1;
  EXPECT_FALSE(is_rigid(bad_row));
  Eigen::Matrix4d nan = M;
  nan(0, 3) = std::nan("");
  EXPECT_FALSE(is_rigid(nan));
  EXPECT_THROW(to_pose_checked(scaled, "calibration.json: T_world_camera"), Error);
  EXPECT_NO_THROW(to_pose_checked(M, "x"));
}

TEST(Pose, NearestRotationRepairsRoundedMatrices) {
  Eigen::Matrix3d R = make_pose_rpy(0.4, -0.3, 1.2, Eigen::Vector3d::Zero()).linear();
  Eigen::Matrix3d rounded = (R * 1e4).array().round() / 1e4;
  const Eigen::Matrix3d fixed = nearest_rotation(rounded);
  EXPECT_LT((fixed.transpose() * fixed - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((fixed - R).norm(), 1e-3);
}

TEST(Pose, MakePoseRpyComposesZyx) {
  const Eigen::Isometry3d T = make_pose_rpy(0, 0, kPi / 2, Eigen::Vector3d::Zero());
  EXPECT_TRUE((T * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

}  // namespace
}  // namespace recal
