#include "recal/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "recal/core/pose.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "sim_test_scenes.hpp"

namespace recal::sim {
namespace {

using testing::box;
using testing::plane;
using testing::scene_of;

const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

RenderOptions with_float_depth() {
  RenderOptions o;
  o.float_depth = true;
  o.true_depth = true;
  o.labels = true;
  return o;
}

TEST(Renderer, NoiseFreeDepthEqualsTheAnalyticDistanceToATiltedPlane) {
  const Renderer renderer(Intrinsics::kinect_v2(), SensorModel::ideal());
  const Eigen::Vector3d centre(0.1, -0.05, 1.5);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  const RenderResult r = renderer.render(scene_of({plane(centre, normal)}), kIdentity, with_float_depth());
  int checked = 0;
  double worst = 0.0;
  for (int v = 0; v < r.depth_m.height; ++v) {
    for (int u = 0; u < r.depth_m.width; ++u) {
      const Eigen::Vector3d d = renderer.rays().ray(u, v).cast<double>();
      const double expected = normal.dot(centre) / normal.dot(d);  // plane n.(t d) = n.c
      const float z = r.depth_m.at(u, v);
      ASSERT_FALSE(std::isnan(z)) << "pixel " << u << "," << v;
      worst = std::max(worst, std::abs(z - expected));
      // The quantised image is the same depth to the nearest millimetre.
      ASSERT_NEAR(r.frame.depth.at(u, v) * 1e-3, expected, 0.5e-3 + 1e-6);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 512 * 424);
  EXPECT_LT(worst, 1e-4);
}

// The first face of an oriented box a ray meets, by intersecting the six face planes (independent of the
// renderer's slab test).
double box_depth(const Eigen::Isometry3d& T, const Eigen::Vector3d& half, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d n = sign * T.linear().col(axis);
      const Eigen::Vector3d on_face = T.translation() + half[axis] * n;
      if (n.dot(d) >= 0) continue;  // back face
      const double t = n.dot(on_face) / n.dot(d);
      const Eigen::Vector3d local = T.inverse() * Eigen::Vector3d(t * d);
      if ((local.cwiseAbs() - half).maxCoeff() <= 1e-9) best = std::min(best, t);
    }
  }
  return best;
}

TEST(Renderer, NoiseFreeDepthEqualsTheAnalyticDistanceToARotatedBox) {
  const Renderer renderer(Intrinsics::kinect_v2(), SensorModel::ideal());
  const Eigen::Isometry3d T = make_pose_rpy(0.4, -0.3, 0.7, Eigen::Vector3d(0.15, -0.1, 1.3));
  const Eigen::Vector3d half(0.25, 0.18, 0.12);
  const RenderResult r = renderer.render(scene_of({box(T, half)}), kIdentity, with_float_depth());
  int on_box = 0, disagree = 0;
  double worst = 0.0;
  for (int v = 0; v < 424; ++v) {
    for (int u = 0; u < 512; ++u) {
      const double expected = box_depth(T, half, renderer.rays().ray(u, v).cast<double>());
      const float z = r.depth_m.at(u, v);
      if (std::isinf(expected) != std::isnan(z)) {
        ++disagree;  // only possible for rays grazing an edge within rounding
        continue;
      }
      if (std::isnan(z)) continue;
      ++on_box;
      worst = std::max(worst, std::abs(z - expected));
    }
  }
  EXPECT_GT(on_box, 10000);
  EXPECT_LE(disagree, 5);
  EXPECT_LT(worst, 1e-4);
}

TEST(Renderer, RaysFollowTheLensDistortion) {
  // Every pixel is rendered along its RayTable ray: a rendered point projects back (with distortion) onto its own
  // pixel, while the pinhole model alone misses the image corners by pixels.
  const Intrinsics k = Intrinsics::kinect_v2();
  const Renderer renderer(k, SensorModel::ideal());
  const RenderResult r =
      renderer.render(scene_of({plane({0, 0, 1.5}, {0.2, 0.1, -1.0})}), kIdentity, with_float_depth());
  double worst = 0.0, pinhole_corner = 0.0;
  for (int v = 0; v < 424; v += 17) {
    for (int u = 0; u < 512; u += 17) {
      const Eigen::Vector3d p = r.depth_m.at(u, v) * renderer.rays().ray(u, v).cast<double>();
      worst = std::max(worst, (k.project(p) - Eigen::Vector2d(u, v)).norm());
    }
  }
  const Eigen::Vector3d corner = r.depth_m.at(0, 0) * renderer.rays().ray(0, 0).cast<double>();
  pinhole_corner = (k.project_pinhole(corner) - Eigen::Vector2d(0, 0)).norm();
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(pinhole_corner, 3.0);
}

TEST(Renderer, IrFollowsAlbedoCosineOverRangeSquared) {
  const SensorModel sensor = SensorModel::ideal();
  const Renderer renderer(Intrinsics::kinect_v2(), sensor);
  const Eigen::Vector3d centre(0, 0, 1.8), normal = Eigen::Vector3d(-0.4, 0.0, -1.0).normalized();
  const double albedo = 0.6;
  const RenderResult r = renderer.render(scene_of({plane(centre, normal, albedo)}), kIdentity, with_float_depth());
  for (int v = 10; v < 424; v += 41) {
    for (int u = 10; u < 512; u += 37) {
      const Eigen::Vector3d d = renderer.rays().ray(u, v).cast<double>();
      const double z = normal.dot(centre) / normal.dot(d);
      const double range = z * d.norm();
      const double cos_theta = std::abs(normal.dot(d)) / d.norm();
      const double expected = sensor.ir_gain * albedo * cos_theta / (range * range) / d.squaredNorm();
      EXPECT_NEAR(r.frame.ir->at(u, v), expected, 0.5 + 1e-4 * expected) << u << "," << v;
    }
  }
}

double valid_fraction(const RenderResult& r) {
  std::size_t valid = 0;
  for (std::uint16_t d : r.frame.depth.pixels) valid += d != 0;
  return static_cast<double>(valid) / static_cast<double>(r.frame.depth.pixels.size());
}

TEST(Renderer, InvalidPixelsOutOfRangeAndForWeakReturns) {
  const Renderer renderer;  // the full Kinect v2 model
  const Eigen::Vector3d facing(0, 0, -1);
  EXPECT_EQ(valid_fraction(renderer.render(scene_of({plane({0, 0, 0.45}, facing)}), kIdentity)), 0.0);
  EXPECT_EQ(valid_fraction(renderer.render(scene_of({plane({0, 0, 4.7}, facing, 1.0, 20.0)}), kIdentity)), 0.0);
  EXPECT_EQ(valid_fraction(renderer.render(scene_of({plane({0, 0, 1.5}, facing, 0.004)}), kIdentity)), 0.0);
  EXPECT_EQ(valid_fraction(renderer.render(scene_of({plane({0, 0, 1.5}, facing, 0.8)}), kIdentity)), 1.0);
  EXPECT_EQ(valid_fraction(renderer.render(SceneSnapshot{}, kIdentity)), 0.0);
}

TEST(Renderer, ValidPixelRatioMatchesTheAmplitudeThreshold) {
  // A dark plane whose expected return crosses min_amplitude inside the image (fall-off towards the corners):
  // exactly the pixels above the threshold are valid, noise or not.
  const SensorModel sensor;
  const Renderer renderer(Intrinsics::kinect_v2(), sensor);
  const Eigen::Vector3d centre(0, 0, 2.0), normal = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();
  const double albedo = 0.05;
  const RenderResult r = renderer.render(scene_of({plane(centre, normal, albedo)}), kIdentity);
  std::size_t expected_valid = 0;
  for (int v = 0; v < 424; ++v) {
    for (int u = 0; u < 512; ++u) {
      const Eigen::Vector3d d = renderer.rays().ray(u, v).cast<double>();
      const double z = normal.dot(centre) / normal.dot(d);
      const double range = z * d.norm();
      const double amplitude =
          sensor.ir_gain * albedo * std::abs(normal.dot(d)) / d.norm() / (range * range) / d.squaredNorm();
      expected_valid += amplitude >= sensor.min_amplitude;
    }
  }
  const double expected = static_cast<double>(expected_valid) / (512.0 * 424.0);
  ASSERT_GT(expected, 0.2);
  ASSERT_LT(expected, 0.9);
  EXPECT_NEAR(valid_fraction(r), expected, 0.01);
}

TEST(Renderer, BrightCloseSurfacesSaturateAndLoseDepth) {
  const Renderer renderer;
  const RenderResult r = renderer.render(scene_of({plane({0, 0, 0.55}, {0, 0, -1}, 2.0)}), kIdentity);
  EXPECT_EQ(r.frame.ir->at(256, 204), 65535);
  EXPECT_EQ(r.frame.depth.at(256, 204), 0);
}

// A box in front of a wall: the silhouette is a depth discontinuity.
SceneSnapshot box_before_wall() {
  return scene_of({plane({0, 0, 2.0}, {0, 0, -1}, 0.7),
                   box(make_pose_rpy(0, 0, 0.3, Eigen::Vector3d(0, 0, 1.1)), Eigen::Vector3d(0.2, 0.2, 0.1))});
}

int in_between(const RenderResult& r) {
  int n = 0;
  for (std::uint16_t d : r.frame.depth.pixels) n += d > 1050 && d < 1950;
  return n;
}

TEST(Renderer, FlyingPixelsAppearAtDepthEdgesAndTheEdgeFilterRemovesMost) {
  SensorModel sensor;
  sensor.edge_filter_removal = 0.0;
  const int all_mixed = in_between(Renderer(Intrinsics::kinect_v2(), sensor).render(box_before_wall(), kIdentity));
  sensor.edge_filter_removal = 0.7;
  const int filtered = in_between(Renderer(Intrinsics::kinect_v2(), sensor).render(box_before_wall(), kIdentity));
  sensor.flying_pixels = false;
  const int without = in_between(Renderer(Intrinsics::kinect_v2(), sensor).render(box_before_wall(), kIdentity));
  EXPECT_GT(all_mixed, 200);  // a ring around a ~120 px box
  EXPECT_NEAR(static_cast<double>(filtered) / all_mixed, 0.3, 0.08);
  EXPECT_EQ(without, 0);
}

TEST(Renderer, MultipathBiasesConcaveCornersOutwards) {
  // Floor and wall meeting in a concave edge seen obliquely.
  const SceneSnapshot corner =
      scene_of({plane({0, 0.4, 2.0}, {0, -1, 0}, 0.8), plane({0, 0, 2.6}, {0, 0, -1}, 0.8)});
  SensorModel sensor = SensorModel::ideal();
  const RenderResult direct = Renderer(Intrinsics::kinect_v2(), sensor).render(corner, kIdentity, with_float_depth());
  sensor.multipath = true;
  const RenderResult biased = Renderer(Intrinsics::kinect_v2(), sensor).render(corner, kIdentity, with_float_depth());
  // The wall meets the floor at image row ~260 (y = 0.4 m at z = 2.6 m). The floor close to the wall (row 263,
  // 11 cm from it) is lit strongly by the wall and seen at a grazing angle: a large bias; the floor 1.8 m in front
  // of the wall (row 400) has none. Everywhere the bias lengthens the range.
  double near_corner = 0.0, far_from_corner = 0.0;
  for (int u = 200; u < 312; ++u) {
    for (int v = 0; v < 424; ++v) {
      const float a = direct.depth_m.at(u, v), b = biased.depth_m.at(u, v);
      if (std::isnan(a) || std::isnan(b)) continue;
      EXPECT_GE(b, a - 1e-6f);
    }
    near_corner += biased.depth_m.at(u, 263) - direct.depth_m.at(u, 263);
    far_from_corner += biased.depth_m.at(u, 400) - direct.depth_m.at(u, 400);
  }
  near_corner /= 112;
  far_from_corner /= 112;
  EXPECT_GT(near_corner, 2e-3);
  EXPECT_LT(far_from_corner, 1e-4);
}

TEST(Renderer, ResultsDoNotDependOnThreadsAndRepeatExactly) {
  const Scene scene = builtin_scene("filled-bench");
  SceneState state;
  for (std::size_t i = 0; i < scene.people.size(); ++i) {
    state.people.push_back(pose_person(scene.people[i], scene.bench, state.T_room_bench, 3, static_cast<int>(i), 0));
  }
  const SceneSnapshot snap = snapshot(scene, state);
  const Renderer renderer(Intrinsics::kinect_v2(), scene.sensor);
  RenderOptions one;
  one.seed = 3;
  RenderOptions two = one;
  two.num_threads = 2;
  const RenderResult a = renderer.render(snap, scene.T_world_camera, one);
  const RenderResult b = renderer.render(snap, scene.T_world_camera, two);
  const RenderResult c = renderer.render(snap, scene.T_world_camera, one);
  EXPECT_EQ(a.frame.depth.pixels, b.frame.depth.pixels);
  EXPECT_EQ(a.frame.ir->pixels, b.frame.ir->pixels);
  EXPECT_EQ(a.people_mask.pixels, b.people_mask.pixels);
  EXPECT_EQ(a.frame.depth.pixels, c.frame.depth.pixels);
  RenderOptions other = one;
  other.frame_key = 1;
  EXPECT_NE(renderer.render(snap, scene.T_world_camera, other).frame.depth.pixels, a.frame.depth.pixels);
  // People are in view and marked.
  std::size_t person_pixels = 0;
  for (std::uint8_t m : a.people_mask.pixels) person_pixels += m != 0;
  EXPECT_GT(person_pixels, 2000u);
}

}  // namespace
}  // namespace recal::sim
