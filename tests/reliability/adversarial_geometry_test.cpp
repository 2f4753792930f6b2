// Degenerate and adversarial geometry through the Recalibrator: scenes that cannot pin down the camera (only the
// floor, only the flat table top), scenes that invite a wrong match (a grid of identical boxes moved by exactly one
// period) and people filling most of the view. Whatever the verdict, recal must never accept a wrong pose: a
// rejection must give the reason that fits the scene, and an acceptance must be right within 5 mm and 0.25 degree.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "recal/core/pose.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario.hpp"
#include "recal/sim/scene_json.hpp"

namespace recal {
namespace {

using nlohmann::json;

constexpr double kMaxAcceptedTranslationErrorM = 0.005;
constexpr double kMaxAcceptedRotationErrorDeg = 0.25;

/// The empty-table cell without its objects, people and walls: the starting point of every scene below.
json bare_cell() {
  json cell = sim::builtin_scene_json("empty-table");
  cell["name"] = "adversarial";
  cell["objects"] = json::array();
  cell["people"] = json::array();
  cell["room"]["walls"] = json::array();
  return cell;
}

/// The camera 1 m above the floor, 2.6 m to the side of the bench, looking straight down: nothing but concrete.
json floor_only() {
  json cell = bare_cell();
  cell["name"] = "floor-only";
  cell["camera"] = {{"position", {2.6, -0.2, 0.1}}, {"look_at", {2.6, 0.0, -0.9}}};
  return cell;
}

/// No floor, no walls: the camera 0.6 m above the bare laminate top sees the table and nothing else.
json flat_table() {
  json cell = bare_cell();
  cell["name"] = "flat-table";
  cell["room"]["floor"] = false;
  cell["camera"] = {{"position", {0.0, -0.02, 0.6}}, {"look_at", {0.0, 0.0, 0.0}}};
  return cell;
}

/// Seven by three boxes of one size and one texture (the same material seed) on a 0.2 m grid over the bench top.
json identical_boxes() {
  json cell = bare_cell();
  cell["name"] = "identical-boxes";
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 3; ++j) {
      cell["objects"].push_back({{"type", "box"},
                                 {"name", "box-" + std::to_string(i) + "-" + std::to_string(j)},
                                 {"position", {-0.6 + 0.2 * i, -0.2 + 0.2 * j, 0.0}},
                                 {"size", {0.12, 0.12, 0.1}},
                                 {"material", {{"preset", "cardboard"}, {"seed", 5}}}});
    }
  }
  return cell;
}

/// The filled bench (every direction constrained) with three tall people standing shoulder to shoulder right under
/// the camera, between it and the bench: their heads and shoulders hide most of the view.
json people_in_view() {
  json cell = sim::builtin_scene_json("filled-bench");
  cell["name"] = "people-in-view";
  cell["people"] = json::array();
  for (int k = 0; k < 3; ++k) {
    cell["people"].push_back({{"name", "close-" + std::to_string(k)},
                              {"position", {0.3 * (k - 1), -0.1}},
                              {"facing_deg", 90},
                              {"height", 2.0}});
  }
  return cell;
}

struct Outcome {
  RecalibrationResult result;
  Eigen::Isometry3d truth;
  double person_fraction = 0;  ///< share of the current frame's pixels that show a person
};

Outcome recalibrate(const json& cell, const std::string& scenario, const std::string& variant, std::uint64_t seed,
                    bool person_in_current = false, bool keypoints = true) {
  const sim::Scene scene = sim::scene_from_json(cell, cell["name"].get<std::string>());
  sim::ScenarioSpec spec = sim::scenario_spec(scenario, variant, seed);
  spec.people_reference = false;
  spec.people_current = person_in_current;
  const sim::ScenarioResult s = sim::run_scenario(scene, spec);
  std::vector<Frame> reference;
  for (const auto& f : s.reference.frames) reference.push_back(f.frame);
  const ReferenceModel model(s.reference.calibration, reference, ReferenceOptions{});
  RecalibrationOptions options;
  options.use_keypoints = keypoints;
  Outcome o{Recalibrator(model, options).recalibrate(s.current.frames[0].frame), s.T_reference_current, 0};
  const auto& mask = s.current.frames[0].people_mask.pixels;
  o.person_fraction = static_cast<double>(std::count_if(mask.begin(), mask.end(), [](auto v) { return v != 0; })) /
                      static_cast<double>(std::max<std::size_t>(1, mask.size()));
  return o;
}

std::string describe(const Outcome& o) {
  const RecalibrationResult& r = o.result;
  return std::string(r.accepted ? "accepted" : "rejected") + " (" + to_string(r.reason) + "): " + r.explanation +
         "; mode " + to_string(r.mode) + ", coarse " + to_string(r.coarse_source) + " (" +
         std::to_string(r.keypoint_inliers) + " inliers), fine " + to_string(r.fine.status) + ", " +
         std::to_string(r.fine.degeneracy.degenerate_dofs) + " degenerate dofs, " +
         std::to_string(r.fine.num_source_points) + " points" +
         "; error " + std::to_string(1e3 * translation_distance_m(r.T_reference_current, o.truth)) + " mm, " +
         std::to_string(rad_to_deg(rotation_distance_rad(r.T_reference_current, o.truth))) + " deg";
}

/// The contract: accepted means right; rejected means one of `reasons`.
void expect_never_wrong(const Outcome& o, const std::set<RejectReason>& reasons) {
  const RecalibrationResult& r = o.result;
  ::testing::Test::RecordProperty("outcome", describe(o));
  SCOPED_TRACE(describe(o));
  if (r.accepted) {
    EXPECT_LT(translation_distance_m(r.T_reference_current, o.truth), kMaxAcceptedTranslationErrorM);
    EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_reference_current, o.truth)), kMaxAcceptedRotationErrorDeg);
  } else {
    EXPECT_TRUE(reasons.count(r.reason)) << "rejected for another reason than the scene calls for";
  }
}

// A plane leaves three motions free (two slides and the turn about its normal): the camera slid 1 cm and turned
// half a degree over bare concrete.
TEST(AdversarialGeometry, OnlyTheFloorIsRejectedAsDegenerate) {
  const Outcome o = recalibrate(floor_only(), "camera-bump", "tx=0.01,rz_deg=0.5", 3);
  expect_never_wrong(o, {RejectReason::kDegenerate});
  EXPECT_FALSE(o.result.accepted) << describe(o);
}

// The empty table top alone, the camera slid 1 cm along it.
//
// Seen 0.6 m above the bare top, noisy normals lend the plane's three free directions 2 % of the information of the
// best-constrained one; counted per pixel, recal accepted the unmoved pose (error = the whole slide). Counted per
// patch with the normals' noise taken out (registration/patch_information.hpp), nothing pins them.
TEST(AdversarialGeometry, FlatEmptyTableSlideIsRejectedAsDegenerate) {
  for (const char* motion : {"tx=0.01", "ty=0.01", "tx=0.003", "rz_deg=1", "tx=0.01,rz_deg=0.5"}) {
    for (std::uint64_t seed : {1u, 3u}) {
      const Outcome o = recalibrate(flat_table(), "camera-bump", motion, seed);
      SCOPED_TRACE(std::string(motion) + ", seed " + std::to_string(seed));
      expect_never_wrong(o, {RejectReason::kDegenerate});
      EXPECT_FALSE(o.result.accepted) << describe(o);
    }
  }
}

// The camera moved by exactly one grid period: box k now sits where box k+1 was, so the boxes alone say "nothing
// moved". Only the bench's edges and the floor tell the truth.
TEST(AdversarialGeometry, IdenticalBoxesMovedByOnePeriodAreNeverAcceptedWrong) {
  const Outcome o = recalibrate(identical_boxes(), "camera-bump", "tx=0.2", 3);
  // recal finds the unmoved pose; the boxes that agree there pin the turn about the vertical weakly (kUncertain or
  // kDegenerate); the others are what a disagreement check would say.
  expect_never_wrong(o, {RejectReason::kDegenerate, RejectReason::kUncertain, RejectReason::kCoarseFailed,
                         RejectReason::kNotConverged, RejectReason::kDisagreement, RejectReason::kLowOverlap,
                         RejectReason::kMotionTooLarge});
}

// The same period without keypoints: only the depth searches (the wider basin, and the dense stage alone) and the
// verdict stand between the repetition and a wrong pose.
TEST(AdversarialGeometry, IdenticalBoxesMovedByOnePeriodWithoutKeypointsAreNeverAcceptedWrong) {
  const Outcome o = recalibrate(identical_boxes(), "camera-bump", "tx=0.2", 3, false, false);
  expect_never_wrong(o, {RejectReason::kDegenerate, RejectReason::kUncertain, RejectReason::kCoarseFailed,
                         RejectReason::kNotConverged, RejectReason::kDisagreement, RejectReason::kLowOverlap,
                         RejectReason::kAmbiguous, RejectReason::kMotionTooLarge});
}

// A small bump among identical boxes: nothing ambiguous about it, the repetition must not confuse the coarse stage.
// kUncertain: the repetition can hold the dense stage a fraction of a degree off, and the surfaces that then agree
// pin the pose less well than the tolerance asks.
TEST(AdversarialGeometry, IdenticalBoxesSmallBumpIsNeverAcceptedWrong) {
  const Outcome o = recalibrate(identical_boxes(), "camera-bump", "tx=0.005,rz_deg=0.3", 3);
  expect_never_wrong(o, {RejectReason::kDegenerate, RejectReason::kDisagreement, RejectReason::kUncertain});
}

// People under the camera hide most of the scene in the current frame (the reference is clear) after a small bump.
TEST(AdversarialGeometry, PeopleFillingTheViewAreNeverAcceptedWrong) {
  const Outcome o = recalibrate(people_in_view(), "camera-bump", "tx=0.004,rz_deg=0.2", 3, true);
  ASSERT_GT(o.person_fraction, 0.5) << "the scene does not do what it is meant to";
  // kDegenerate: what is left in view (the floor and parts of the bench) can leave directions weakly constrained.
  expect_never_wrong(o, {RejectReason::kTooFewPoints, RejectReason::kCoarseFailed, RejectReason::kLowOverlap,
                         RejectReason::kDisagreement, RejectReason::kUncertain, RejectReason::kDegenerate});
}

}  // namespace
}  // namespace recal
