#include <gtest/gtest.h>

#include <random>

#include "recal/core/pose.hpp"
#include "recal/registration/umeyama.hpp"

namespace recal {
namespace {

TEST(Umeyama, RecoversAKnownTransformFarFromTheOrigin) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Isometry3d T = make_pose_rpy(0.3, -0.7, 2.0, Eigen::Vector3d(1000.5, -2000.25, 300));
  std::vector<Eigen::Vector3d> s, t;
  for (int i = 0; i < 50; ++i) {
    s.emplace_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) + Eigen::Vector3d(5000, 5000, 5000));
    t.push_back(T * s.back());
  }
  Eigen::Isometry3d estimate;
  ASSERT_TRUE(umeyama(s, t, {}, estimate));
  EXPECT_LT(translation_distance_m(estimate, T), 1e-7);
  EXPECT_LT(rotation_distance_rad(estimate, T), 1e-10);
}

TEST(Umeyama, MergedAccumulatorsEqualOne) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Isometry3d T = make_pose_rpy(0.1, 0.2, 0.3, Eigen::Vector3d(0.1, 0.2, 0.3));
  UmeyamaAccumulator all, a, b;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d s(u(rng), u(rng), u(rng));
    const double w = 0.5 + std::abs(u(rng));
    all.add(s, T * s, w);
    (i % 2 ? a : b).add(s, T * s, w);
  }
  a.merge(b);
  Eigen::Isometry3d Ta, Tall;
  ASSERT_TRUE(all.solve(Tall));
  ASSERT_TRUE(a.solve(Ta));
  EXPECT_LT(translation_distance_m(Ta, Tall), 1e-12);
  EXPECT_LT(rotation_distance_rad(Ta, Tall), 1e-12);
}

TEST(Umeyama, RefusesDegenerateInput) {
  std::vector<Eigen::Vector3d> s = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  Eigen::Isometry3d T;
  EXPECT_FALSE(umeyama(s, s, {}, T));
  EXPECT_FALSE(umeyama({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, {}, T));
}

TEST(Umeyama, NeverReturnsAReflection) {
  // Planar points mirrored: the best proper rotation, not the reflection.
  std::vector<Eigen::Vector3d> s = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  std::vector<Eigen::Vector3d> t;
  for (auto p : s) t.emplace_back(p.x(), p.y(), -p.z());
  Eigen::Isometry3d T;
  ASSERT_TRUE(umeyama(s, t, {}, T));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace recal
