#include "recal/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/snapshot.hpp"

namespace recal::sim {
namespace {

// Correspondences between the current and the reference frame under the frames' true poses: every valid pixel of
// `current` that passes `use` is backprojected with its frame's T_world_camera and projected into the reference
// camera (with the reference T_world_camera). Where it lands on a valid reference pixel away from depth edges, the
// depth difference [m] and the relative IR difference are recorded: surfaces that did not move must agree in
// both (the IR texture is attached to the surfaces, so a wrong pose shows even on planes).
struct Residuals {
  std::vector<double> depth;
  std::vector<double> ir;
};

Residuals static_point_residuals(const ScenarioResult& r, const std::function<bool(std::size_t)>& use) {
  const Calibration& calibration = r.reference.calibration;
  const Backprojector backprojector(calibration);
  const SimulatedFrame& ref = r.reference.frames[0];
  const SimulatedFrame& cur = r.current.frames[0];
  PointCloud world;
  backprojector.backproject(cur.frame.depth, cur.truth.T_world_camera, world);
  const Eigen::Isometry3d T_reference_world = ref.truth.T_world_camera.inverse();
  Residuals out;
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (!world.is_valid(i) || !use(i)) continue;
    const Eigen::Vector3d p = T_reference_world * world.points[i].cast<double>();
    if (p.z() <= 0.3) continue;
    const Eigen::Vector2d uv = calibration.camera.project(p);
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (u < 1 || v < 1 || u >= 511 || v >= 423) continue;
    const std::uint16_t d = ref.frame.depth.at(u, v);
    if (d == 0) continue;
    bool edge = false;  // a neighbour more than 1 cm away in depth
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) edge = edge || std::abs(ref.frame.depth.at(u + du, v + dv) - d) > 10;
    }
    if (edge) continue;
    out.depth.push_back(std::abs(d * calibration.depth_scale_m - p.z()));
    const double ir_ref = ref.frame.ir->at(u, v), ir_cur = cur.frame.ir->pixels[i];
    out.ir.push_back(std::abs(ir_cur - ir_ref) / std::max(ir_ref, 1.0));
  }
  return out;
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * (values.size() - 1))];
}

TEST(Scenario, CameraBumpGroundTruthIsSelfConsistent) {
  const ScenarioResult r = make_scenario("keypoints-x", "10", 4);
  const SimulatedFrame& ref = r.reference.frames[0];
  const SimulatedFrame& cur = r.current.frames[0];
  // The camera moved 10 cm along world x, the world did not move.
  EXPECT_TRUE(ref.truth.T_world_camera.isApprox(r.reference.calibration.T_world_camera));
  EXPECT_TRUE((cur.truth.T_world_camera.translation() - ref.truth.T_world_camera.translation())
                  .isApprox(Eigen::Vector3d(0.1, 0, 0)));
  EXPECT_TRUE(cur.truth.T_world_camera.linear().isApprox(ref.truth.T_world_camera.linear()));
  EXPECT_TRUE(cur.truth.T_world_bench->isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(r.T_reference_current.isApprox(ref.truth.T_world_camera.inverse() * cur.truth.T_world_camera));
  // The current recording still carries the calibration the system had (now stale).
  EXPECT_TRUE(r.current.calibration.T_world_camera.isApprox(r.reference.calibration.T_world_camera));

  const auto everything = [](std::size_t) { return true; };
  const Residuals residuals = static_point_residuals(r, everything);
  ASSERT_GT(residuals.depth.size(), 100000u);
  EXPECT_LT(quantile(residuals.depth, 0.5), 2.5e-3);  // two independent noisy samples of the same surface
  EXPECT_LT(quantile(residuals.depth, 0.9), 6e-3);
  // Same texture (range, angle and IR noise change it a little; texture edges see the 1 px rounding).
  EXPECT_LT(quantile(residuals.ir, 0.8), 0.25);
  // With the stale calibration instead of the true pose the comparison falls apart: the check can fail.
  ScenarioResult wrong = r;
  wrong.current.frames[0].truth.T_world_camera = ref.truth.T_world_camera;
  const Residuals stale = static_point_residuals(wrong, everything);
  EXPECT_GT(quantile(stale.depth, 0.9), 2e-2);
  EXPECT_GT(quantile(stale.ir, 0.8), 0.35);
}

TEST(Scenario, BenchShiftMovesTheWorldFrameWithTheBench) {
  SimulationOptions options;
  options.labels = true;
  const ScenarioResult r = make_scenario("bench-shift", "tx=0.06,ty=-0.03,rz_deg=3", 2, options);
  const SimulatedFrame& cur = r.current.frames[0];
  ASSERT_TRUE(cur.truth.T_world_bench.has_value());
  EXPECT_NEAR(cur.truth.T_world_bench->translation().x(), 0.06, 1e-12);
  EXPECT_NEAR(rad_to_deg(rotation_angle_rad(*cur.truth.T_world_bench)), 3.0, 1e-9);
  // The camera did not move in the room, so in the bench-attached world frame it moved by the inverse push.
  EXPECT_TRUE(cur.truth.T_world_camera.isApprox(cur.truth.T_world_bench->inverse() * r.reference.calibration.T_world_camera));
  // Bench and objects land where the reference saw them; the room (floor, wall) does not.
  auto on_group = [&](std::initializer_list<SurfaceGroup> groups) {
    return [&cur, groups](std::size_t i) {
      const auto g = static_cast<SurfaceGroup>(cur.group.pixels[i]);
      return std::find(groups.begin(), groups.end(), g) != groups.end();
    };
  };
  const Residuals bench = static_point_residuals(r, on_group({SurfaceGroup::kBench, SurfaceGroup::kObject}));
  ASSERT_GT(bench.depth.size(), 50000u);
  EXPECT_LT(quantile(bench.depth, 0.5), 2.5e-3);
  EXPECT_LT(quantile(bench.depth, 0.9), 6e-3);
  EXPECT_LT(quantile(bench.ir, 0.9), 0.3);
  const Residuals room = static_point_residuals(r, on_group({SurfaceGroup::kRoom}));
  ASSERT_GT(room.depth.size(), 1000u);
  EXPECT_GT(quantile(room.depth, 0.97), 5e-2);
  EXPECT_GT(quantile(room.ir, 0.9), 0.4);
}

TEST(Scenario, SameSeedSameBytesAndThreadsDoNotMatter) {
  const ScenarioSpec spec = scenario_spec("people", "", 9);
  const Scene scene = builtin_scene(spec.scene, 0);
  SimulationOptions two;
  two.num_threads = 2;
  const ScenarioResult a = run_scenario(scene, spec);
  const ScenarioResult b = run_scenario(scene, spec, two);
  EXPECT_EQ(a.current.frames[0].frame.depth.pixels, b.current.frames[0].frame.depth.pixels);
  EXPECT_EQ(a.current.frames[0].frame.ir->pixels, b.current.frames[0].frame.ir->pixels);
  EXPECT_EQ(a.current.frames[0].people_mask.pixels, b.current.frames[0].people_mask.pixels);
  EXPECT_EQ(a.settings, b.settings);
  // People moved between the recordings, and another seed gives other noise.
  EXPECT_NE(a.reference.frames[0].people_mask.pixels, a.current.frames[0].people_mask.pixels);
  const ScenarioResult c = run_scenario(scene, scenario_spec("people", "", 10));
  EXPECT_NE(a.current.frames[0].frame.depth.pixels, c.current.frames[0].frame.depth.pixels);
}

std::size_t count_set(const GrayImage& mask) {
  return static_cast<std::size_t>(std::count_if(mask.pixels.begin(), mask.pixels.end(), [](std::uint8_t m) { return m != 0; }));
}

TEST(Scenario, StudyCasesCropAsTheStudyDid) {
  const ScenarioResult full = make_scenario("full", "", 1);
  const ScenarioResult no_people = make_scenario("no-people", "", 1);
  const ScenarioResult no_floor = make_scenario("no-floor", "", 1);
  const ScenarioResult no_noise = make_scenario("no-noise", "", 1);
  EXPECT_EQ(full.spec.scene, "empty-table");
  const SimulatedFrame& f = full.current.frames[0];
  ASSERT_GT(count_set(f.people_mask), 1000u);
  // Same scene, same noise: each case only removes pixels.
  const Calibration& calibration = full.current.calibration;
  const Backprojector backprojector(calibration);
  std::size_t valid[4] = {0, 0, 0, 0};
  const ScenarioResult* cases[4] = {&full, &no_people, &no_floor, &no_noise};
  for (int c = 0; c < 4; ++c) {
    const SimulatedFrame& frame = cases[c]->current.frames[0];
    PointCloud world;
    backprojector.backproject(frame.frame.depth, calibration.T_world_camera, world);
    for (std::size_t i = 0; i < world.size(); ++i) {
      if (!world.is_valid(i)) continue;
      ++valid[c];
      ASSERT_EQ(frame.frame.depth.pixels[i], f.frame.depth.pixels[i]);
      if (c >= 1) {
        ASSERT_EQ(f.people_mask.pixels[i], 0);
      }
      if (c >= 2) {
        ASSERT_GE(world.points[i].z(), -0.2f - 1e-4f);
      }
    }
  }
  EXPECT_GT(valid[0], valid[1]);
  EXPECT_GT(valid[1], valid[2]);
  EXPECT_GT(valid[2], valid[3]);
  EXPECT_GT(valid[3], 40000u);  // the table top
  EXPECT_EQ(full.settings["crop"], "none");
  EXPECT_EQ(no_noise.settings["crop"], "table-only");
}

TEST(Scenario, NamedCasesAndVariants) {
  for (const std::string& name : scenario_names()) {
    const ScenarioSpec spec = scenario_spec(name);
    EXPECT_FALSE(spec.variant.empty()) << name;
    EXPECT_FALSE(spec.description.empty()) << name;
  }
  EXPECT_NEAR(scenario_spec("keypoints-x", "15").camera_motion.translation_m.x(), 0.15, 1e-12);
  EXPECT_TRUE(scenario_spec("keypoints-xy", "20").camera_motion.translation_m.isApprox(Eigen::Vector3d(0.2, 0.1, 0)));
  EXPECT_NEAR(scenario_spec("keypoints-z").camera_motion.translation_m.z(), 0.11, 1e-12);
  EXPECT_NEAR(rad_to_deg(scenario_spec("keypoints-rotation", "large").camera_motion.angle_rad()), 10.0, 1e-9);
  EXPECT_EQ(scenario_spec("keypoints-rotation", "large").moved_objects.size(), 2u);
  const Motion random = scenario_spec("camera-bump", "random:0.3,20", 5).camera_motion;
  EXPECT_NEAR(random.translation_norm_m(), 0.3, 1e-12);
  EXPECT_NEAR(rad_to_deg(random.angle_rad()), 20.0, 1e-9);
  EXPECT_FALSE(random.translation_m.isApprox(scenario_spec("camera-bump", "random:0.3,20", 6).camera_motion.translation_m));
  EXPECT_NEAR(scenario_spec("camera-bump", "tx=0.01,rz_deg=2").camera_motion.rotation_rad.z(), deg_to_rad(2.0), 1e-12);
  EXPECT_THROW(scenario_spec("teleport"), Error);
  EXPECT_THROW(scenario_spec("camera-bump", "tx=0.6"), Error);
  EXPECT_THROW(scenario_spec("camera-bump", "random:0.1,50"), Error);
  EXPECT_THROW(scenario_spec("camera-bump", "tq=1"), Error);
  EXPECT_THROW(scenario_spec("keypoints-rotation", "huge"), Error);
  EXPECT_THROW(scenario_spec("ir-gain", "lots"), Error);
}

TEST(Scenario, KnockedObjectMovesAndTheRestStays) {
  SimulationOptions options;
  options.labels = true;
  const ScenarioResult r = make_scenario("object-moved", "box-small:tx=0.05", 3, options);
  const Scene scene = builtin_scene("filled-bench");
  const std::uint16_t id = static_cast<std::uint16_t>(*scene.find_object("box-small") + 1);
  std::size_t before = 0, after = 0, both = 0;
  for (std::size_t i = 0; i < r.reference.frames[0].object_id.size(); ++i) {
    const bool a = r.reference.frames[0].object_id.pixels[i] == id, b = r.current.frames[0].object_id.pixels[i] == id;
    before += a;
    after += b;
    both += a && b;
  }
  EXPECT_GT(before, 500u);
  EXPECT_NEAR(static_cast<double>(after), static_cast<double>(before), 0.2 * before);
  EXPECT_LT(both, before);  // it moved in the image
  EXPECT_TRUE(r.T_reference_current.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Scenario, IrGainChangeScalesTheImage) {
  const ScenarioResult r = make_scenario("ir-gain", "0.5", 1);
  double ref = 0, cur = 0;
  for (std::size_t i = 0; i < r.reference.frames[0].frame.ir->size(); ++i) {
    ref += r.reference.frames[0].frame.ir->pixels[i];
    cur += r.current.frames[0].frame.ir->pixels[i];
  }
  EXPECT_NEAR(cur / ref, 0.5, 0.03);
}

TEST(Scenario, SequenceConcatenatesReferenceAndCurrent) {
  ScenarioSpec spec = scenario_spec("camera-bump", "x5", 1);
  spec.frames = 2;
  spec.people_reference = spec.people_current = true;
  const ScenarioResult r = run_scenario(builtin_scene("filled-bench"), spec);
  const SimulatedRecording sequence = as_sequence(r);
  ASSERT_EQ(sequence.frames.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(sequence.frames[static_cast<std::size_t>(k)].frame.index, k);
  EXPECT_TRUE(sequence.frames[1].truth.T_world_camera.isApprox(r.reference.frames[1].truth.T_world_camera));
  EXPECT_TRUE(sequence.frames[2].truth.T_world_camera.isApprox(r.current.frames[0].truth.T_world_camera));
  // People move from frame to frame within a recording.
  EXPECT_NE(r.reference.frames[0].people_mask.pixels, r.reference.frames[1].people_mask.pixels);
}

}  // namespace
}  // namespace recal::sim
