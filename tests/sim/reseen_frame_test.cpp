#include "recal/sim/reseen_frame.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/motion.hpp"
#include "recal/sim/renderer.hpp"
#include "sim_test_scenes.hpp"
#include "support/test_data.hpp"

namespace recal::sim {
namespace {

using testing::box;
using testing::plane;
using testing::scene_of;

Calibration calibration_of(const Intrinsics& camera, const SensorModel& sensor) {
  Calibration c;
  c.camera = camera;
  c.depth_scale_m = sensor.depth_step_m;
  c.invalid_depth_values = {0, 65535};
  c.depth_range_m = std::make_pair(sensor.min_depth_m, sensor.max_depth_m);
  return c;
}

Intrinsics pinhole_kinect() {
  Intrinsics camera = Intrinsics::kinect_v2();
  camera.distortion = Distortion{};
  return camera;
}

// The Kinect v2 geometry with the rational lens of an Azure Kinect depth camera (its factory k1-k6, p1, p2).
Intrinsics rational_camera() {
  Intrinsics camera = Intrinsics::kinect_v2();
  camera.distortion = Distortion{0.548, -0.0210, 2.06e-5, -7.21e-5, -0.00265, 0.890, 0.0861, -0.0139};
  return camera;
}

ReseenOptions noise_free() {
  ReseenOptions o;
  o.noise = false;
  return o;
}

// The filled bench as the Kinect sees it (all sensor effects: noise, holes, mixed pixels).
struct Rendered {
  Scene scene = builtin_scene("filled-bench");
  Renderer renderer{Intrinsics::kinect_v2(), scene.sensor};
  Frame frame = renderer.render(snapshot(scene, SceneState{}), scene.T_world_camera).frame;
  Calibration calibration = calibration_of(renderer.intrinsics(), scene.sensor);
};

const Rendered& filled_bench() {
  static const Rendered r;
  return r;
}

std::size_t valid_count(const DepthImage& depth) {
  return static_cast<std::size_t>(
      std::count_if(depth.pixels.begin(), depth.pixels.end(), [](std::uint16_t d) { return d != 0; }));
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1))];
}

TEST(ReseenFrame, IdentityWithoutNoiseReproducesEveryPixel) {
  const Rendered& r = filled_bench();
  const Frame same = reseen_frame(r.frame, r.calibration, Eigen::Isometry3d::Identity(), noise_free());
  ASSERT_GT(valid_count(r.frame.depth), 150000u);
  EXPECT_EQ(same.depth.pixels, r.frame.depth.pixels);  // valid pixels to the raw unit, holes stay holes
  ASSERT_TRUE(same.ir);
  for (std::size_t i = 0; i < same.depth.size(); ++i) {
    if (r.frame.depth.pixels[i] != 0) {
      ASSERT_EQ(same.ir->pixels[i], r.frame.ir->pixels[i]) << "pixel " << i;
    }
  }
}

TEST(ReseenFrame, IdentityWithNoiseDiffersByTheCalibrationsAxialSigma) {
  const Rendered& r = filled_bench();
  const Frame noisy = reseen_frame(r.frame, r.calibration, Eigen::Isometry3d::Identity());
  double sum2 = 0.0;
  std::size_t n = 0, lost = 0;
  for (std::size_t i = 0; i < noisy.depth.size(); ++i) {
    const std::uint16_t d = r.frame.depth.pixels[i];
    if (d == 0) continue;
    if (noisy.depth.pixels[i] == 0) {
      ++lost;  // pushed out of the depth range
      continue;
    }
    const double z = d * 1e-3;
    const double sigma = std::hypot(r.calibration.depth_noise.sigma_m(z), 1e-3 / std::sqrt(12.0));
    const double e = (noisy.depth.pixels[i] - d) * 1e-3 / sigma;
    sum2 += e * e;
    ++n;
  }
  EXPECT_LT(lost, n / 1000);
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(n)), 1.0, 0.1);
}

TEST(ReseenFrame, SameSeedSameBytesOnAnyThreadCount) {
  const Rendered& r = filled_bench();
  const Eigen::Isometry3d T = random_motion(0.05, deg_to_rad(3.0), 11).apply(Eigen::Isometry3d::Identity());
  ReseenOptions one;
  one.seed = 5;
  ReseenOptions two = one;
  two.num_threads = 2;
  ReseenOptions other = one;
  other.seed = 6;
  const Frame a = reseen_frame(r.frame, r.calibration, T, one);
  const Frame b = reseen_frame(r.frame, r.calibration, T, two);
  EXPECT_EQ(frame_checksum(a), frame_checksum(b));
  EXPECT_EQ(a.depth.pixels, b.depth.pixels);
  EXPECT_NE(a.depth.pixels, reseen_frame(r.frame, r.calibration, T, other).depth.pixels);
}

// Renders the bench at A and at B = A * T_A_B with a noise-free sensor, warps A's image to B and compares it with
// the renderer's own image at B on the surfaces that A saw.
struct WarpComparison {
  std::size_t seen_by_a = 0;    // valid at B, and A saw the same surface point
  std::size_t warped = 0;       // of those, valid in the warped image
  std::vector<double> error_m;  // |warped - rendered| where both are valid
};

WarpComparison compare_with_renderer(const Intrinsics& camera) {
  const Scene scene = builtin_scene("filled-bench");
  const SensorModel ideal = SensorModel::ideal();
  const Renderer renderer(camera, ideal);
  const SceneSnapshot snap = snapshot(scene, SceneState{});
  const Eigen::Isometry3d T_world_a = scene.T_world_camera;
  const Eigen::Isometry3d T_a_b = random_motion(0.05, deg_to_rad(3.0), 3).apply(Eigen::Isometry3d::Identity());
  const Frame a = renderer.render(snap, T_world_a).frame;
  const Frame b = renderer.render(snap, T_world_a * T_a_b).frame;
  const Frame warped = reseen_frame(a, calibration_of(camera, ideal), T_a_b, noise_free());
  WarpComparison c;
  for (int v = 0; v < 424; ++v) {
    for (int u = 0; u < 512; ++u) {
      const std::uint16_t d = b.depth.at(u, v);
      if (d == 0) continue;
      // Not seen by A: outside its image, invalid there, or behind something else (a disocclusion).
      const Eigen::Vector3d p_a = T_a_b * (d * 1e-3 * renderer.rays().ray(u, v).cast<double>());
      const Eigen::Vector2d uv = camera.project(p_a);
      const int ua = static_cast<int>(std::lround(uv.x())), va = static_cast<int>(std::lround(uv.y()));
      if (!a.depth.contains(ua, va) || a.depth.at(ua, va) == 0 || a.depth.at(ua, va) * 1e-3 < p_a.z() - 0.02) continue;
      ++c.seen_by_a;
      if (warped.depth.at(u, v) == 0) continue;
      ++c.warped;
      c.error_m.push_back(std::abs(warped.depth.at(u, v) - d) * 1e-3);
    }
  }
  return c;
}

void expect_matches_renderer(const WarpComparison& c) {
  ASSERT_GT(c.seen_by_a, 150000u);
  EXPECT_GT(c.warped, c.seen_by_a - c.seen_by_a / 50);
  EXPECT_LE(quantile(c.error_m, 0.5), 1e-3);
  EXPECT_LE(quantile(c.error_m, 0.95), 2e-3);
  // Larger errors only along depth edges, where the two images sample different sides of the edge.
  EXPECT_LE(quantile(c.error_m, 0.99), 5e-3);
}

TEST(ReseenFrame, WarpMatchesTheRenderersImageFromTheMovedCamera) {
  expect_matches_renderer(compare_with_renderer(Intrinsics::kinect_v2()));
}

TEST(ReseenFrame, WarpMatchesTheRenderersImageWithoutLensDistortion) {
  expect_matches_renderer(compare_with_renderer(pinhole_kinect()));
}

TEST(ReseenFrame, WarpMatchesTheRenderersImageThroughARationalLens) {
  expect_matches_renderer(compare_with_renderer(rational_camera()));
}

TEST(ReseenFrame, OcclusionShadowStaysInvalid) {
  // A box whose front is 0.8 m from the camera before a wall at 1.5 m; the camera moves 3 cm to the right and sees
  // wall that the box hid: a strip of 366 px * 0.03 m * (1/0.8 - 1/1.5) m^-1 = 6.4 px, narrower than the longest
  // triangle side, so only the depth-edge test keeps it open.
  const Renderer renderer(pinhole_kinect(), SensorModel::ideal());
  const SceneSnapshot snap =
      scene_of({plane({0, 0, 1.5}, {0, 0, -1}), box(make_pose_rpy(0, 0, 0, {0, 0, 0.9}), {0.15, 0.2, 0.1})});
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();
  T_a_b.translation() = Eigen::Vector3d(0.03, 0, 0);
  RenderOptions labels;
  labels.labels = true;
  const Frame a = renderer.render(snap, Eigen::Isometry3d::Identity()).frame;
  const RenderResult b = renderer.render(snap, T_a_b, labels);
  const Calibration calibration = calibration_of(renderer.intrinsics(), SensorModel::ideal());
  const Frame warped = reseen_frame(a, calibration, T_a_b, noise_free());
  std::size_t shadow = 0, filled = 0, wall = 0, wall_kept = 0;
  for (int v = 0; v < 424; ++v) {
    for (int u = 0; u < 512; ++u) {
      const std::size_t i = b.frame.depth.index(u, v);
      if (b.group.pixels[i] != static_cast<std::uint8_t>(SurfaceGroup::kRoom)) continue;
      // Where did A see this wall point?
      const Eigen::Vector3d p_b = b.frame.depth.pixels[i] * 1e-3 * renderer.rays().ray(u, v).cast<double>();
      const Eigen::Vector2d uv = calibration.camera.project(T_a_b * p_b);
      const int ua = static_cast<int>(std::lround(uv.x())), va = static_cast<int>(std::lround(uv.y()));
      if (!a.depth.contains(ua, va)) continue;
      const bool hidden_from_a = a.depth.at(ua, va) < 1200;  // A saw the box there
      if (hidden_from_a) {
        ++shadow;
        filled += warped.depth.pixels[i] != 0;
      } else {
        ++wall;
        wall_kept += warped.depth.pixels[i] != 0;
      }
    }
  }
  EXPECT_GT(shadow, 6u * 100u);             // the strip beside the box, its full height
  EXPECT_LE(filled, shadow / 50);           // at most its rounded border
  EXPECT_GT(wall_kept, wall - wall / 100);  // the rest of the wall is whole
}

TEST(ReseenFrame, SlantedPlaneSeenMoreSquarelyHasNoPinholes) {
  // A floor seen at ~70 degrees incidence; the camera tilts 8 degrees towards it, so its pixels spread apart.
  const Renderer renderer(pinhole_kinect(), SensorModel::ideal());
  const SceneSnapshot snap = scene_of({plane({0, 0.6, 1.5}, Eigen::Vector3d(0, -1, -0.35))});
  const Frame a = renderer.render(snap, Eigen::Isometry3d::Identity()).frame;
  const Eigen::Isometry3d T_a_b = make_pose({1, 0, 0}, deg_to_rad(-8.0), {0, 0.05, 0});
  const Frame warped =
      reseen_frame(a, calibration_of(renderer.intrinsics(), SensorModel::ideal()), T_a_b, noise_free());
  std::size_t valid = 0, pinholes = 0;
  for (int v = 1; v < 423; ++v) {
    for (int u = 1; u < 511; ++u) {
      const auto d = [&](int du, int dv) { return warped.depth.at(u + du, v + dv); };
      valid += d(0, 0) != 0;
      pinholes += d(0, 0) == 0 && d(-1, 0) != 0 && d(1, 0) != 0 && d(0, -1) != 0 && d(0, 1) != 0;
    }
  }
  EXPECT_GT(valid, 20000u);
  EXPECT_EQ(pinholes, 0u);
}

TEST(ReseenFrame, RejectsMismatchedImagesAndBadMotions) {
  const Rendered& r = filled_bench();
  Frame small = r.frame;
  small.depth = DepthImage(320, 240, 0);
  EXPECT_THROW(reseen_frame(small, r.calibration, Eigen::Isometry3d::Identity()), Error);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.1;
  EXPECT_THROW(reseen_frame(r.frame, r.calibration, scaled), Error);
  ReseenOptions bad;
  bad.max_triangle_side_px = 0.0;
  EXPECT_THROW(reseen_frame(r.frame, r.calibration, Eigen::Isometry3d::Identity(), bad), Error);
}

// A real TUM fr1/xyz frame (Kinect v1, 640x480, colour) re-seen from a camera bumped 5 cm and 3 degrees.
TEST(ReseenFrame, RealFrameBumpedAndBackAgreesWithItself) {
  RECAL_SHARED_DATA_OR_SKIP(input, "tum_fr1_xyz_dvo_pairs/case_1");
  recal::testing::TempDir dir;
  import_dataset(input, dir / "rec");
  const RecordingReader recording(dir / "rec");
  const Calibration& calibration = recording.calibration();
  const Frame original = recording.read_frame(0);
  ASSERT_TRUE(original.color);
  const Eigen::Isometry3d T = random_motion(0.05, deg_to_rad(3.0), 7).apply(Eigen::Isometry3d::Identity());
  const ReseenFrameWarper warper(calibration);
  const Frame bumped = warper.warp(original, T, noise_free());
  const Frame back = warper.warp(bumped, T.inverse(), noise_free());

  // The bumped frame's points, taken back into the reference camera by T, lie on the original surfaces.
  const RayTable rays(calibration.camera);
  std::vector<double> relative;
  for (int v = 0; v < bumped.depth.height; ++v) {
    for (int u = 0; u < bumped.depth.width; ++u) {
      const std::uint16_t d = bumped.depth.at(u, v);
      if (!calibration.is_valid_depth(d)) continue;
      const Eigen::Vector3d p = T * (d * calibration.depth_scale_m * rays.ray(u, v).cast<double>());
      const Eigen::Vector2d uv = calibration.camera.project(p);
      const int ur = static_cast<int>(std::lround(uv.x())), vr = static_cast<int>(std::lround(uv.y()));
      if (!original.depth.contains(ur, vr) || !calibration.is_valid_depth(original.depth.at(ur, vr))) continue;
      relative.push_back(std::abs(original.depth.at(ur, vr) * calibration.depth_scale_m - p.z()) / p.z());
    }
  }
  ASSERT_GT(relative.size(), 150000u);
  EXPECT_LT(quantile(relative, 0.5), 0.001);
  EXPECT_LT(quantile(relative, 0.9), 0.005);

  // And back: most pixels return, with their depth and colour.
  std::size_t valid = 0, returned = 0, same_depth = 0, same_colour = 0;
  for (std::size_t i = 0; i < original.depth.size(); ++i) {
    if (!calibration.is_valid_depth(original.depth.pixels[i])) continue;
    ++valid;
    if (!calibration.is_valid_depth(back.depth.pixels[i])) continue;
    ++returned;
    same_depth += std::abs(back.depth.pixels[i] - original.depth.pixels[i]) <= 0.01 * original.depth.pixels[i];
    same_colour += back.color->pixels[i] == original.color->pixels[i];
  }
  EXPECT_GT(returned, valid * 90 / 100);
  EXPECT_GT(same_depth, returned * 95 / 100);
  EXPECT_GT(same_colour, returned * 80 / 100);
}

}  // namespace
}  // namespace recal::sim
