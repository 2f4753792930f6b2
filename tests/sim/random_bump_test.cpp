#include <gtest/gtest.h>

#include <algorithm>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/motion.hpp"

namespace recal::sim {
namespace {

TEST(RandomBump, MagnitudesSpanTheirRangesAndDirectionsVary) {
  BumpRange range;
  range.min_distance_m = 0.01;
  range.max_distance_m = 0.05;
  range.min_angle_rad = deg_to_rad(1.0);
  range.max_angle_rad = deg_to_rad(3.0);
  double d_lo = 1, d_hi = 0, a_lo = 1, a_hi = 0;
  Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero();
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Motion m = random_bump(range, seed);
    d_lo = std::min(d_lo, m.translation_norm_m());
    d_hi = std::max(d_hi, m.translation_norm_m());
    a_lo = std::min(a_lo, m.angle_rad());
    a_hi = std::max(a_hi, m.angle_rad());
    mean_direction += m.translation_m.normalized() / 200.0;
  }
  EXPECT_GE(d_lo, 0.01);
  EXPECT_LE(d_hi, 0.05);
  EXPECT_LT(d_lo, 0.012);
  EXPECT_GT(d_hi, 0.048);
  EXPECT_GE(a_lo, deg_to_rad(1.0));
  EXPECT_LE(a_hi, deg_to_rad(3.0) + 1e-12);
  EXPECT_LT(a_lo, deg_to_rad(1.1));
  EXPECT_GT(a_hi, deg_to_rad(2.9));
  EXPECT_LT(mean_direction.norm(), 0.2);  // uniform on the sphere: the mean of 200 unit vectors is ~0.07
}

TEST(RandomBump, SameSeedSameMotion) {
  const Motion a = random_bump(BumpRange{}, 42), b = random_bump(BumpRange{}, 42), c = random_bump(BumpRange{}, 43);
  EXPECT_EQ(a.translation_m, b.translation_m);
  EXPECT_EQ(a.rotation_rad, b.rotation_rad);
  EXPECT_NE(a.translation_m, c.translation_m);
}

TEST(RandomBump, RejectsReversedOrNegativeRanges) {
  BumpRange reversed;
  reversed.min_distance_m = 0.1;
  reversed.max_distance_m = 0.05;
  EXPECT_THROW(random_bump(reversed, 1), Error);
  BumpRange negative;
  negative.min_angle_rad = -0.1;
  EXPECT_THROW(random_bump(negative, 1), Error);
}

}  // namespace
}  // namespace recal::sim
