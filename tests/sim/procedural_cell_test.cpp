#include "recal/sim/procedural_cell.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/renderer.hpp"
#include "recal/sim/snapshot.hpp"

namespace recal::sim {
namespace {

constexpr double kDeg = kPi / 180.0;

RenderOptions with_labels() {
  RenderOptions o;
  o.labels = true;
  return o;
}

// The cell as its camera sees it, people (if any) standing at rest.
RenderResult render(const Scene& scene, const Eigen::Isometry3d& T_world_camera, const SensorModel& sensor,
                    const RenderOptions& options = with_labels()) {
  SceneState state;
  for (const Person& p : scene.people) state.people.push_back(rest_pose(p, -scene.bench.height_m));
  return Renderer(Intrinsics::kinect_v2(), sensor).render(snapshot(scene, state), T_world_camera, options);
}

RenderResult render(const Scene& scene, const SensorModel& sensor = SensorModel{}) {
  return render(scene, scene.T_world_camera, sensor);
}

int loose_objects(const Scene& scene) {
  return static_cast<int>(std::count_if(scene.objects.begin(), scene.objects.end(),
                                        [](const SceneObject& o) { return o.name.rfind("item-", 0) == 0; }));
}

double tilt_deg(const Eigen::Isometry3d& T_world_camera) {
  return rad_to_deg(std::asin(-T_world_camera.linear()(2, 2)));
}

TEST(ProceduralCell, SameSeedSameCell) {
  // The scene is parsed from the description, so equal descriptions are equal scenes (and images).
  for (CellFamily family : cell_families()) {
    const ProceduralCell a = procedural_cell(family, 7), b = procedural_cell(family, 7);
    EXPECT_EQ(a.scene_json, b.scene_json) << to_string(family);
    EXPECT_NE(a.scene_json, procedural_cell(family, 8).scene_json) << to_string(family);
    EXPECT_EQ(a.description, b.description);
  }
  const ProceduralCell cell = procedural_cell(CellFamily::kWorkCell, 7);
  EXPECT_EQ(rearrange_bench(cell, 3).scene_json, rearrange_bench(cell, 3).scene_json);
}

TEST(ProceduralCell, WorkCellsSpanCameraHeightsTiltsAndObjectCounts) {
  double h_lo = 10, h_hi = 0, tilt_lo = 90, tilt_hi = 0;
  int objects_lo = 99, objects_hi = 0, shelves = 0, walls = 0, with_people = 0, cells = 50;
  for (int seed = 0; seed < cells; ++seed) {
    const ProceduralCell c = procedural_cell(CellFamily::kWorkCell, static_cast<std::uint64_t>(seed));
    const Scene& s = c.scene;
    ASSERT_EQ(c.label, "work-cell");
    EXPECT_FALSE(c.degenerate);
    EXPECT_TRUE(c.free_translations_world.empty() && c.free_rotations_world.empty());
    // From the scene itself, not from what the generator says it drew.
    const double height = s.T_world_camera.translation().z() + s.bench.height_m;
    const double tilt = tilt_deg(s.T_world_camera);
    EXPECT_NEAR(height, c.camera_height_m, 1e-9);
    EXPECT_NEAR(tilt, rad_to_deg(c.camera_tilt_rad), 1e-9);
    EXPECT_GE(height, 0.6);
    EXPECT_LE(height, 2.5);
    EXPECT_GE(tilt, 20.0 - 1e-9);
    EXPECT_LE(tilt, 90.0);
    h_lo = std::min(h_lo, height);
    h_hi = std::max(h_hi, height);
    tilt_lo = std::min(tilt_lo, tilt);
    tilt_hi = std::max(tilt_hi, tilt);
    const int n = loose_objects(s);
    EXPECT_EQ(n, c.objects);
    EXPECT_LE(n, 15);
    objects_lo = std::min(objects_lo, n);
    objects_hi = std::max(objects_hi, n);
    shelves += s.find_object("shelf").has_value();
    walls += !s.room.walls.empty();
    with_people += !s.people.empty();
    // The optical axis meets the table top, 0.7-2.5 m away, inside the workspace box.
    const Eigen::Vector3d eye = s.T_world_camera.translation(), axis = s.T_world_camera.linear().col(2);
    const double range = -eye.z() / axis.z();
    EXPECT_GE(range, 0.7 - 1e-9);
    EXPECT_LE(range, 2.5 + 1e-9);
    const Eigen::Vector3d hit = eye + range * axis;
    EXPECT_LE(std::abs(hit.x()), 0.5 * s.bench.length_m);
    EXPECT_LE(std::abs(hit.y()), 0.5 * s.bench.depth_m);
    EXPECT_TRUE(s.workspace_world().contains(hit));
  }
  EXPECT_LT(h_lo, 0.9);
  EXPECT_GT(h_hi, 2.2);
  EXPECT_LT(tilt_lo, 25.0);
  EXPECT_GT(tilt_hi, 80.0);
  EXPECT_LE(objects_lo, 1);
  EXPECT_GE(objects_hi, 14);
  for (int present : {shelves, walls, with_people}) {
    EXPECT_GT(present, cells / 10);
    EXPECT_LT(present, cells - cells / 10);
  }
}

TEST(ProceduralCell, RendersAsValidKinectV2FramesLookingAtTheBench) {
  for (CellFamily family : cell_families()) {
    for (std::uint64_t seed = 0; seed < 2; ++seed) {
      const ProceduralCell c = procedural_cell(family, seed);
      const RenderResult r = render(c.scene);
      ASSERT_EQ(r.frame.depth.width, 512);
      ASSERT_EQ(r.frame.depth.height, 424);
      ASSERT_TRUE(r.frame.ir && r.frame.ir->same_size(512, 424));
      std::size_t valid = 0, bench = 0;
      for (std::size_t i = 0; i < r.frame.depth.size(); ++i) {
        const std::uint16_t d = r.frame.depth.pixels[i];
        if (d == 0) continue;
        ++valid;
        EXPECT_TRUE(d >= 500 && d <= 4500);
        const auto group = static_cast<SurfaceGroup>(r.group.pixels[i]);
        bench += group == SurfaceGroup::kBench || group == SurfaceGroup::kObject;
      }
      EXPECT_GT(valid, r.frame.depth.size() / 2) << c.description;
      EXPECT_GT(bench, r.frame.depth.size() / 20) << c.description;
    }
  }
}

// How far [m] the noise-free depth image of a cell changes when its camera moves: the largest change of a pixel
// (infinite where a pixel gains or loses its depth).
class DepthChange {
 public:
  explicit DepthChange(const Scene& scene) : scene_(scene), before_(depth_m(scene.T_world_camera)) {}

  double to(const Eigen::Isometry3d& T_world_moved) const {
    const Image<float> after = depth_m(T_world_moved);
    double worst = 0.0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      const float za = before_.pixels[i], zb = after.pixels[i];
      if (std::isnan(za) != std::isnan(zb)) return std::numeric_limits<double>::infinity();
      if (!std::isnan(za)) worst = std::max(worst, static_cast<double>(std::abs(za - zb)));
    }
    return worst;
  }

 private:
  Image<float> depth_m(const Eigen::Isometry3d& T_world_camera) const {
    RenderOptions o;
    o.float_depth = true;
    return render(scene_, T_world_camera, SensorModel::ideal(), o).depth_m;
  }
  const Scene& scene_;
  Image<float> before_;
};

// The camera moved by a translation in world axes, and turned about a world axis through the bench origin.
Eigen::Isometry3d moved(const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& translation_m,
                        const Eigen::Vector3d& rotation_rad = Eigen::Vector3d::Zero()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3_exp(rotation_rad);
  T.translation() = translation_m;
  return T * T_world_camera;
}

TEST(ProceduralCell, DegenerateCellsLeaveTheirFreeDirectionsUnseen) {
  for (CellFamily family : {CellFamily::kFlatTable, CellFamily::kFloorOnly, CellFamily::kExtrusion}) {
    const ProceduralCell c = procedural_cell(family, 3);
    SCOPED_TRACE(c.description);
    EXPECT_TRUE(c.degenerate);
    EXPECT_EQ(c.label, "degenerate:" + to_string(family));
    ASSERT_FALSE(c.free_translations_world.empty());
    EXPECT_THROW(rearrange_bench(c, 1), Error);
    // Moving along a free direction changes no pixel; moving up changes them, and so does moving across an
    // extrusion (its profile is not a plane).
    const DepthChange change(c.scene);
    const Eigen::Isometry3d& T = c.scene.T_world_camera;
    for (const Eigen::Vector3d& t : c.free_translations_world) EXPECT_LT(change.to(moved(T, 0.08 * t)), 1e-5);
    for (const Eigen::Vector3d& w : c.free_rotations_world) {
      EXPECT_LT(change.to(moved(T, Eigen::Vector3d::Zero(), 5 * kDeg * w)), 1e-5);
    }
    EXPECT_GT(change.to(moved(T, {0, 0, 0.05})), 0.02);
    if (family == CellFamily::kExtrusion) {
      EXPECT_GT(change.to(moved(T, {0, 0.05, 0})), 0.02);
    }
  }
}

TEST(ProceduralCell, PlanarCellsShowOnePlaneAndNothingElse) {
  for (CellFamily family : {CellFamily::kFlatTable, CellFamily::kFloorOnly}) {
    for (std::uint64_t seed = 0; seed < 2; ++seed) {
      const ProceduralCell c = procedural_cell(family, seed);
      SCOPED_TRACE(c.description);
      const Renderer renderer(Intrinsics::kinect_v2(), c.scene.sensor);
      const RenderResult r = render(c.scene);
      std::size_t valid = 0, on_plane = 0, other_group = 0;
      for (int v = 0; v < 424; ++v) {
        for (int u = 0; u < 512; ++u) {
          const std::size_t i = r.frame.depth.index(u, v);
          const std::uint16_t d = r.frame.depth.pixels[i];
          if (d == 0) continue;
          ++valid;
          const Eigen::Vector3d p = c.scene.T_world_camera * (d * 1e-3 * renderer.rays().ray(u, v).cast<double>());
          on_plane += std::abs(p.z()) < 0.01;  // the top surface is world z = 0
          other_group += r.group.pixels[i] != static_cast<std::uint8_t>(SurfaceGroup::kBench);
        }
      }
      EXPECT_GT(on_plane, valid - valid / 1000);
      EXPECT_EQ(other_group, 0u);
      if (family == CellFamily::kFlatTable) {
        EXPECT_GT(valid, r.frame.depth.size() * 99 / 100);  // no edge in view
      }
    }
  }
}

TEST(ProceduralCell, RearrangedBenchDiffersOnlyOnBenchObjects) {
  int changed_cells = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const ProceduralCell c = procedural_cell(CellFamily::kWorkCell, seed);
    const BenchRearrangement r = rearrange_bench(c, 40 + seed);
    SCOPED_TRACE(c.description + " / " + r.description);
    EXPECT_FALSE(r.moved.empty() && r.added.empty() && r.removed.empty());
    // Names: moved ones are in both, removed ones only before, added ones only after.
    for (const std::string& n : r.moved) EXPECT_TRUE(c.scene.find_object(n) && r.scene.find_object(n));
    for (const std::string& n : r.removed) EXPECT_TRUE(c.scene.find_object(n) && !r.scene.find_object(n));
    for (const std::string& n : r.added) EXPECT_TRUE(!c.scene.find_object(n) && r.scene.find_object(n));
    // Room, bench, fixtures, people and camera are the same description.
    for (const char* key : {"bench", "room", "camera", "people"})
      EXPECT_EQ(c.scene_json[key], r.scene_json[key]) << key;
    for (const nlohmann::json& o : c.scene_json["objects"]) {
      if (o["name"].get<std::string>().rfind("item-", 0) == 0) continue;
      EXPECT_TRUE(std::count(r.scene_json["objects"].begin(), r.scene_json["objects"].end(), o) == 1) << o["name"];
    }
    // Rendered noise-free from the same camera, the two images differ only where a bench object is in either.
    const RenderResult before = render(c.scene, SensorModel::ideal()), after = render(r.scene, SensorModel::ideal());
    std::size_t differ = 0, differ_elsewhere = 0;
    const auto object = static_cast<std::uint8_t>(SurfaceGroup::kObject);
    for (std::size_t i = 0; i < before.frame.depth.size(); ++i) {
      const bool same = before.frame.depth.pixels[i] == after.frame.depth.pixels[i] &&
                        before.group.pixels[i] == after.group.pixels[i];
      if (same) continue;
      ++differ;
      differ_elsewhere += before.group.pixels[i] != object && after.group.pixels[i] != object;
    }
    EXPECT_EQ(differ_elsewhere, 0u);
    changed_cells += differ > 100;
  }
  EXPECT_GE(changed_cells, 2);  // a change may hide behind something, not in every cell
}

TEST(ProceduralCell, CellScenarioCarriesTheTruthAndTheWorkspace) {
  const ProceduralCell c = procedural_cell(CellFamily::kWorkCell, 5);
  CellEvents events;
  events.seed = 3;
  events.camera_motion = random_bump(BumpRange{}, 9);
  events.bench_motion.translation_m = Eigen::Vector3d(0.03, -0.02, 0.0);
  events.rearrangement = rearrange_bench(c, 2);
  events.people_reference = events.people_current = false;
  SimulationOptions options;
  options.labels = true;
  const ScenarioResult r = cell_scenario(c, events, options);
  // The camera's motion against the bench (the world frame).
  const Eigen::Isometry3d T_room_camera = events.camera_motion.apply(c.scene.T_world_camera);
  const Eigen::Isometry3d T_room_bench = events.bench_motion.apply(Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d expected = c.scene.T_world_camera.inverse() * T_room_bench.inverse() * T_room_camera;
  EXPECT_TRUE(r.T_reference_current.isApprox(expected, 1e-12));
  ASSERT_TRUE(r.reference.calibration.workspace_world);
  EXPECT_EQ(r.reference.calibration.workspace_world->min, c.scene.workspace_world().min);
  EXPECT_EQ(r.reference.calibration.workspace_world->max, c.scene.workspace_world().max);
  EXPECT_TRUE(r.current.calibration.T_world_camera.isApprox(c.scene.T_world_camera));  // stale, as calibrated
  EXPECT_EQ(r.settings["cell"]["family"], "work-cell");
  EXPECT_EQ(r.settings["rearrangement"]["moved"].size(), events.rearrangement->moved.size());
  // Each recording shows its own bench: the surfaces (labels, which no noise touches) are those of its scene
  // rendered at the true pose.
  const Renderer renderer(Intrinsics::kinect_v2(), c.scene.sensor);
  SceneState shifted;
  shifted.T_room_bench = T_room_bench;
  const RenderResult current =
      renderer.render(snapshot(events.rearrangement->scene, shifted), T_room_camera, with_labels());
  const RenderResult reference =
      renderer.render(snapshot(c.scene, SceneState{}), c.scene.T_world_camera, with_labels());
  EXPECT_EQ(current.object_id.pixels, r.current.frames[0].object_id.pixels);
  EXPECT_EQ(current.group.pixels, r.current.frames[0].group.pixels);
  EXPECT_EQ(reference.object_id.pixels, r.reference.frames[0].object_id.pixels);
  EXPECT_NE(current.object_id.pixels, reference.object_id.pixels);
  // A rearrangement belongs to its own cell.
  CellEvents foreign;
  foreign.rearrangement = rearrange_bench(procedural_cell(CellFamily::kWorkCell, 6), 2);
  EXPECT_THROW(cell_scenario(c, foreign), Error);
}

TEST(ProceduralCell, FamilyNamesRoundTrip) {
  for (CellFamily f : cell_families()) EXPECT_EQ(cell_family_from_string(to_string(f)), f);
  EXPECT_THROW(cell_family_from_string("kitchen"), Error);
}

}  // namespace
}  // namespace recal::sim
