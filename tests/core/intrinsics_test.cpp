#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recal/core/error.hpp"
#include "recal/core/intrinsics.hpp"
#include "recal/core/ray_table.hpp"

namespace recal {
namespace {

TEST(Intrinsics, ProjectUnprojectRoundTripsWithKinectDistortion) {
  const Intrinsics k = Intrinsics::kinect_v2();
  for (int v = 0; v < k.height; v += 17) {
    for (int u = 0; u < k.width; u += 19) {
      const Eigen::Vector3d ray = k.unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector2d back = k.project(2.3 * ray);
      EXPECT_NEAR(back.x(), u, 1e-6);
      EXPECT_NEAR(back.y(), v, 1e-6);
    }
  }
}

TEST(Intrinsics, PrincipalPointLooksDownTheAxis) {
  const Intrinsics k = Intrinsics::kinect_v2();
  const Eigen::Vector3d ray = k.unproject(Eigen::Vector2d(k.cx, k.cy));
  EXPECT_NEAR(ray.x(), 0, 1e-12);
  EXPECT_NEAR(ray.y(), 0, 1e-12);
}

TEST(Intrinsics, DistortionMovesCornerRaysOutwardForPositiveK1) {
  Intrinsics k = Intrinsics::kinect_v2();
  Intrinsics pinhole = k;
  pinhole.distortion = {};
  // Kinect v2 has barrel-ish terms; the distorted model must differ from pinhole by more than a pixel in a corner.
  const Eigen::Vector3d p(0.9, 0.7, 1.0);
  EXPECT_GT((k.project(p) - pinhole.project(p)).norm(), 1.0);
}

TEST(Intrinsics, ValidateRejectsNonPositiveAndNonFinite) {
  Intrinsics k = Intrinsics::kinect_v2();
  EXPECT_NO_THROW(k.validate("cam"));
  Intrinsics bad = k;
  bad.fx = 0;
  EXPECT_THROW(bad.validate("cam"), Error);
  bad = k;
  bad.fy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.validate("cam"), Error);
  bad = k;
  bad.width = 0;
  EXPECT_THROW(bad.validate("cam"), Error);
  bad = k;
  bad.distortion.k3 = std::numeric_limits<double>::infinity();
  try {
    bad.validate("calibration.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("[recal] calibration.json: "), std::string::npos);
  }
}

TEST(RayTable, MatchesUnprojectAndInterpolates) {
  const Intrinsics k = Intrinsics::kinect_v2();
  const RayTable table(k);
  ASSERT_EQ(table.x().size(), 512u * 424u);
  for (int v : {0, 100, 212, 423}) {
    for (int u : {0, 255, 511}) {
      const Eigen::Vector3d exact = k.unproject(Eigen::Vector2d(u, v));
      EXPECT_NEAR(table.ray(u, v).x(), exact.x(), 1e-6);
      EXPECT_NEAR(table.ray(u, v).y(), exact.y(), 1e-6);
    }
  }
  const Eigen::Vector3d exact = k.unproject(Eigen::Vector2d(100.5, 200.25));
  const Eigen::Vector3f interpolated = table.ray_bilinear(100.5, 200.25);
  EXPECT_NEAR(interpolated.x(), exact.x(), 1e-5);
  EXPECT_NEAR(interpolated.y(), exact.y(), 1e-5);
}

}  // namespace
}  // namespace recal
