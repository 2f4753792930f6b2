#include "recal/sim/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace recal::sim {
namespace {

TEST(Shapes, BoxHitsTheNearFaceWithItsOutwardNormal) {
  const Shape box = Shape::box({0.5, 0.3, 0.2});
  ShapeHit hit;
  ASSERT_TRUE(intersect(box, {0, 0, -2}, {0, 0, 1}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 1.8, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d(0, 0, -1)));
  // Unnormalised direction: t scales inversely.
  ASSERT_TRUE(intersect(box, {0, 0, -2}, {0, 0, 2}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 0.9, 1e-12);
  // Misses beside it, and t_max cuts it off.
  EXPECT_FALSE(intersect(box, {0.6, 0, -2}, {0, 0, 1}, 1e-6, 1e9, hit));
  EXPECT_FALSE(intersect(box, {0, 0, -2}, {0, 0, 1}, 1e-6, 1.7, hit));
  // An oblique ray enters through the side face x = -0.5.
  ASSERT_TRUE(intersect(box, {-1.5, 0, 0}, {1, 0, 0.05}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 1.0, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
}

TEST(Shapes, CylinderSideAndCaps) {
  const Shape cylinder = Shape::cylinder(0.1, 0.2);
  ShapeHit hit;
  ASSERT_TRUE(intersect(cylinder, {-1, 0, 0}, {1, 0, 0}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 0.9, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  ASSERT_TRUE(intersect(cylinder, {0.05, 0, 1}, {0, 0, -1}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 0.8, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(intersect(cylinder, {-1, 0, 0.25}, {1, 0, 0}, 1e-6, 1e9, hit));
}

TEST(Shapes, SphereAndCapsuleAgreeWithClosedForms) {
  ShapeHit hit;
  ASSERT_TRUE(intersect(Shape::sphere(0.5), {0.3, 0, -3}, {0, 0, 1}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 3 - std::sqrt(0.25 - 0.09), 1e-12);
  EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-12);
  const Shape capsule = Shape::capsule(0.1, 0.3);
  ASSERT_TRUE(intersect(capsule, {0, 0, 2}, {0, 0, -1}, 1e-6, 1e9, hit));  // along the axis: the cap's pole
  EXPECT_NEAR(hit.t, 2 - 0.4, 1e-12);
  ASSERT_TRUE(intersect(capsule, {-2, 0, 0.1}, {1, 0, 0}, 1e-6, 1e9, hit));  // the straight part
  EXPECT_NEAR(hit.t, 1.9, 1e-12);
  EXPECT_FALSE(intersect(capsule, {-2, 0, 0.45}, {1, 0, 0}, 1e-6, 1e9, hit));
}

TEST(Shapes, QuadIsTwoSidedAndBounded) {
  const Shape quad = Shape::quad(1.0, 0.5);
  ShapeHit hit;
  ASSERT_TRUE(intersect(quad, {0, 0, 1}, {0, 0, -1}, 1e-6, 1e9, hit));
  EXPECT_NEAR(hit.t, 1.0, 1e-12);
  ASSERT_TRUE(intersect(quad, {0, 0, -1}, {0, 0, 1}, 1e-6, 1e9, hit));
  EXPECT_FALSE(intersect(quad, {0, 0.6, 1}, {0, 0, -1}, 1e-6, 1e9, hit));
}

}  // namespace
}  // namespace recal::sim
