#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/procedural_cell.hpp"
#include "recal/sim/random.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

using testing::make_pipeline_scenario;
using testing::rotation_error_deg;
using testing::translation_error_m;

struct Case {
  const char* scenario;
  const char* variant;
  MotionMode expected_mode;  ///< kAuto: nothing moved, either mode is right
};

class AcceptedScenario : public ::testing::TestWithParam<Case> {};

// Every camera bump and bench shift of the study's range is accepted and within a millimetre and 0.05 degree
// (the product targets are 0.5 mm / 0.02 deg median; single scenarios get a margin).
TEST_P(AcceptedScenario, IsAcceptedAndCorrect) {
  const Case c = GetParam();
  const auto s = make_pipeline_scenario(c.scenario, c.variant, 7);
  const Recalibrator recalibrator(s.reference);
  const RecalibrationResult r = recalibrator.recalibrate(s.current());
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  if (c.expected_mode != MotionMode::kAuto) {
    EXPECT_EQ(r.mode, c.expected_mode);
  }
  EXPECT_LT(translation_error_m(r.T_reference_current, s.truth()), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.truth()), 0.05);
  // The new extrinsic is the true pose of the current camera in the (bench) world frame.
  const Eigen::Isometry3d& true_pose = s.scenario.current.frames[0].truth.T_world_camera;
  EXPECT_LT(translation_distance_m(r.T_world_camera, true_pose), 0.001);
  // Pinned to the tolerance in every direction, by more than one surface.
  EXPECT_LE(r.translation_bound_m, r.tolerance.translation_m);
  EXPECT_LE(r.rotation_bound_deg, r.tolerance.rotation_deg);
  EXPECT_LE(r.without_one_surface_bound_m, 3 * r.tolerance.translation_m);
}

INSTANTIATE_TEST_SUITE_P(
    Pipeline, AcceptedScenario,
    ::testing::Values(Case{"camera-bump", "x5", MotionMode::kCameraMoved},
                      Case{"camera-bump", "x20", MotionMode::kCameraMoved},
                      Case{"camera-bump", "z11", MotionMode::kCameraMoved},
                      Case{"camera-bump", "rot-large", MotionMode::kCameraMoved},
                      Case{"camera-bump", "tx=0.002,rz_deg=0.1", MotionMode::kCameraMoved},
                      Case{"bench-shift", "", MotionMode::kBenchMoved},
                      Case{"people", "", MotionMode::kAuto},
                      Case{"keypoints-xy", "", MotionMode::kCameraMoved}),
    [](const ::testing::TestParamInfo<Case>& param) {
      std::string name = std::string(param.param.scenario) + "_" + param.param.variant;
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

// An empty flat table moved by hand: sliding along its plane is unobservable; the answer is a rejection that says
// so, never a pose.
TEST(Recalibrator, EmptyTableMovedIsRejectedAsDegenerate) {
  const auto s = make_pipeline_scenario("no-people", "", 3);
  const Recalibrator recalibrator(s.reference);
  const RecalibrationResult r = recalibrator.recalibrate(s.current());
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::kDegenerate) << r.explanation;
  EXPECT_NE(r.explanation.find("translation"), std::string::npos);
}

// The bare table pushed 15 cm and turned 7.7 degrees while the room stayed, with FAST keypoints described by ORB
// (a detector `recal experiment select-detector` may choose): their whole-frame estimate finds the room where it
// was, the table's top gives the depth nothing to see, and "the camera did not move" was once accepted 15 cm off.
// The whole frame cannot tell the camera from unmoved and the bench's own keypoints give no estimate, so the bench
// is registered alone, and its bare top is rejected as degenerate. (Scenario 106 of `recal experiment suite`,
// seed 1; with these keypoints five more of its bench shifts on the bare table were accepted 1-22 cm off.)
TEST(Recalibrator, ABareBenchSlidWhileTheRoomStayedIsNotTakenForAStaticCamera) {
  sim::ScenarioSpec spec = sim::scenario_spec("static", "none", sim::hash_keys(1, 0x5eed, 106));
  spec.scene = "empty-table";
  spec.bench_motion.translation_m = Eigen::Vector3d(-0.0115018097, -0.145887386, 0);
  spec.bench_motion.rotation_rad = Eigen::Vector3d(0, 0, deg_to_rad(-7.73163372));
  spec.people_current = true;
  const sim::ScenarioResult scenario = sim::run_scenario(sim::builtin_scene("empty-table"), spec);
  ReferenceOptions options;
  options.keypoints.features = parse_feature_config("fast+orb");
  const ReferenceModel reference(scenario.reference.calibration, testing::frames_of(scenario.reference), options);
  const RecalibrationResult r = Recalibrator(reference).recalibrate(scenario.current.frames.front().frame);
  EXPECT_EQ(r.mode, MotionMode::kBenchMoved);
  EXPECT_FALSE(r.accepted) << "accepted " << 1e3 * translation_error_m(r.T_reference_current, scenario.T_reference_current)
                           << " mm off: " << r.explanation;
  EXPECT_EQ(r.reason, RejectReason::kDegenerate) << r.explanation;
}

// A 29-degree turn with a 22 cm shift: FAST + BRIEF, the first detector, is neither steered nor multi-scale and
// finds no consensus; ORB, the fallback, matches the turn and the pose is accepted. Without the fallback the
// same frame gives no coarse estimate (never a wrong one), and the depth-only search from the identity, if it
// finds the pose, must find the right one.
TEST(Recalibrator, ATurnBeyondTheFirstDetectorIsMatchedByTheFallback) {
  const char* variant = "tx=-0.073,ty=0.18,tz=0.094,rx_deg=-1,ry_deg=1.9,rz_deg=29.2";
  const auto s = make_pipeline_scenario("camera-bump", variant, 1);
  const RecalibrationResult r = Recalibrator(s.reference).recalibrate(s.current());
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_EQ(r.coarse_source, CoarseSource::kKeypoints);
  EXPECT_EQ(parse_feature_config(r.keypoint_detector).detector, "orb");
  EXPECT_LT(translation_error_m(r.T_reference_current, s.truth()), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.truth()), 0.05);

  ReferenceOptions first_only;
  first_only.fallback_detectors.clear();
  const auto alone = make_pipeline_scenario("camera-bump", variant, 1, first_only);
  const RecalibrationResult without = Recalibrator(alone.reference).recalibrate(alone.current());
  EXPECT_EQ(parse_feature_config(without.keypoint_detector).detector, "fast");
  EXPECT_NE(without.coarse_source, CoarseSource::kKeypoints);
  if (without.accepted) {
    EXPECT_LT(translation_error_m(without.T_reference_current, alone.truth()), 0.001) << without.explanation;
    EXPECT_LT(rotation_error_deg(without.T_reference_current, alone.truth()), 0.05) << without.explanation;
  }
}

// A current sensor twice as noisy as the calibration's model: the frame's own measured noise widens the verdict's
// yardstick, and the pose, accurate thanks to the averaging over tens of thousands of points, is accepted. With
// the widening switched off (max_noise_scale 1) the same frame fails the residual and depth checks, as before.
TEST(Recalibrator, ASensorNoisierThanItsCalibrationIsMeasuredAndAccepted) {
  const auto s = make_pipeline_scenario("extra-noise", "2", 4);
  const RecalibrationResult r = Recalibrator(s.reference).recalibrate(s.current());
  // The simulated sensor itself measures about 1.25 x the model (oblique surfaces, edges); the current one twice that.
  EXPECT_NEAR(r.measured_noise_scale / s.reference->measured_noise_scale(), 2.0, 0.3);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, s.truth()), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.truth()), 0.05);

  RecalibrationOptions model_only;
  model_only.verdict.max_noise_scale = 1.0;
  const RecalibrationResult strict = Recalibrator(s.reference, model_only).recalibrate(s.current());
  EXPECT_FALSE(strict.accepted);
  EXPECT_TRUE(strict.reason == RejectReason::kHighResidual || strict.reason == RejectReason::kDisagreement)
      << to_string(strict.reason);
}

TEST(Recalibrator, AllInvalidDepthIsTooFewPoints) {
  const auto s = make_pipeline_scenario("static", "", 1);
  Frame blank = s.current();
  std::fill(blank.depth.pixels.begin(), blank.depth.pixels.end(), 0);
  const RecalibrationResult r = Recalibrator(s.reference).recalibrate(blank);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::kTooFewPoints);
}

TEST(Recalibrator, FrameOfAnotherSizeIsBadInput) {
  const auto s = make_pipeline_scenario("static", "", 1);
  Frame small;
  small.depth = DepthImage(320, 240, 1000);
  EXPECT_THROW(Recalibrator(s.reference).recalibrate(small), Error);
}

// Without keypoints or a guess, the wider basin finds a 3 cm / 1 deg bump from the identity, and the dense stage
// alone from the identity, a second search, ends at the same pose: accepted.
TEST(Recalibrator, ABumpWithoutKeypointsIsFoundThroughTheWiderBasinAndConfirmedByASecondSearch) {
  const auto s = make_pipeline_scenario("camera-bump", "tx=0.03,rz_deg=1", 6);
  RecalibrationOptions no_keypoints;
  no_keypoints.use_keypoints = false;
  const RecalibrationResult r = Recalibrator(s.reference, no_keypoints).recalibrate(s.current());
  EXPECT_EQ(r.coarse_source, CoarseSource::kIdentity);
  EXPECT_TRUE(r.wide_stage);
  EXPECT_TRUE(r.second_search);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, s.truth()), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.truth()), 0.05);
  EXPECT_LT(r.second_search_distance_m, r.tolerance.translation_m);
}

TEST(Recalibrator, BenchMovedModeNeedsAWorkspace) {
  const auto s = make_pipeline_scenario("static", "", 1);
  Calibration no_workspace = s.reference->calibration();
  no_workspace.workspace_world.reset();
  ReferenceOptions options;
  options.prepare_keypoints = false;
  const ReferenceModel reference(no_workspace, std::vector<Frame>{s.current()}, options);
  RecalibrationOptions bench;
  bench.mode = MotionMode::kBenchMoved;
  try {
    const Recalibrator recalibrator(reference, bench);
    FAIL() << "bench-moved mode without a workspace was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("workspace"), std::string::npos) << e.what();
  }
}

// A user's guess replaces the keypoints; gravity alone recovers a pure tilt well enough for the dense stage.
TEST(Recalibrator, InitialGuessAndGravity) {
  const auto s = make_pipeline_scenario("camera-bump", "tx=0.01,rx_deg=3", 5);
  RecalibrationOptions guess;
  guess.initial_T_reference_current = Eigen::Isometry3d::Identity();
  const RecalibrationResult from_guess = Recalibrator(s.reference, guess).recalibrate(s.current());
  EXPECT_EQ(from_guess.coarse_source, CoarseSource::kInitialGuess);
  ASSERT_TRUE(from_guess.accepted) << from_guess.explanation;
  EXPECT_LT(translation_error_m(from_guess.T_reference_current, s.truth()), 0.001);

  RecalibrationOptions gravity;
  gravity.use_keypoints = false;
  // The true down direction in the current camera: world -z seen through the true current pose.
  const Eigen::Isometry3d& T_world_current = s.scenario.current.frames[0].truth.T_world_camera;
  gravity.gravity_current = T_world_current.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  const RecalibrationResult from_gravity = Recalibrator(s.reference, gravity).recalibrate(s.current());
  EXPECT_EQ(from_gravity.coarse_source, CoarseSource::kGravity);
  EXPECT_LT(rotation_error_deg(from_gravity.T_reference_current_coarse, s.truth()), 0.5);
  ASSERT_TRUE(from_gravity.accepted) << from_gravity.explanation;
  EXPECT_LT(rotation_error_deg(from_gravity.T_reference_current, s.truth()), 0.05);
}

// A depth camera without IR (or a recording whose IR was not kept): the frames of a 5 cm / 3 deg bump with their IR
// dropped have no keypoints at all, and the wider basin with its second search finds the pose.
TEST(Recalibrator, AFrameWithoutIrBumped5CmAnd3DegIsAcceptedFromDepthAlone) {
  const sim::ScenarioResult s = sim::make_scenario("camera-bump", "tx=0.03,ty=-0.03,tz=0.025,rx_deg=1.5,rz_deg=2.6", 2);
  std::vector<Frame> reference = testing::frames_of(s.reference);
  for (Frame& f : reference) f.ir.reset();
  Frame current = s.current.frames.front().frame;
  current.ir.reset();
  const ReferenceModel model(s.reference.calibration, reference, ReferenceOptions{});
  ASSERT_FALSE(model.has_keypoints());
  const RecalibrationResult r = Recalibrator(model).recalibrate(current);
  EXPECT_EQ(r.coarse_source, CoarseSource::kIdentity);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, s.T_reference_current), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.T_reference_current), 0.05);
}

// Beyond the wider basin's reach without IR: procedural cell 1038 (a bench with 4 objects and a person, camera
// 0.95 m up) bumped 15 cm / 8.6 deg. The search from the identity fails, the frames' own geometry (FPFH + RANSAC)
// gives the start, and the dense stage with its second search from the identity start confirms it.
TEST(Recalibrator, ALargeBumpWithoutIrIsFoundFromTheFramesGeometry) {
  const std::uint64_t seed = 1038;
  sim::CellEvents events;
  events.seed = seed;
  events.camera_motion = sim::random_bump({0.0, 0.20, 0.0, deg_to_rad(10.0)}, seed);
  const sim::ScenarioResult s = sim::cell_scenario(sim::procedural_cell(sim::CellFamily::kWorkCell, seed), events);
  ASSERT_GT(s.T_reference_current.translation().norm(), 0.10);
  std::vector<Frame> reference = testing::frames_of(s.reference);
  for (Frame& f : reference) f.ir.reset();
  Frame current = s.current.frames.front().frame;
  current.ir.reset();
  const ReferenceModel model(s.reference.calibration, reference, ReferenceOptions{});
  const RecalibrationResult r = Recalibrator(model).recalibrate(current);
  EXPECT_EQ(r.coarse_source, CoarseSource::kGeometry) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_EQ(r.geometry_status, GlobalRegistrationStatus::kSuccess);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, s.T_reference_current), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.T_reference_current), 0.05);
}

// The frames of procedural cell `seed` (sim/procedural_cell.hpp) with the camera or the bench moved, IR dropped.
struct DepthOnlyCell {
  ReferenceModel model;
  Frame current;
  Eigen::Isometry3d truth;
};
DepthOnlyCell depth_only_cell(std::uint64_t seed, const sim::Motion& camera, const sim::Motion& bench) {
  sim::CellEvents events;
  events.seed = seed;
  events.camera_motion = camera;
  events.bench_motion = bench;
  const sim::ScenarioResult s = sim::cell_scenario(sim::procedural_cell(sim::CellFamily::kWorkCell, seed), events);
  std::vector<Frame> reference = testing::frames_of(s.reference);
  for (Frame& f : reference) f.ir.reset();
  Frame current = s.current.frames.front().frame;
  current.ir.reset();
  return {ReferenceModel(s.reference.calibration, reference, ReferenceOptions{}), current, s.T_reference_current};
}

// Procedural cell 1024 (a bare bench and a shelf) bumped 4.3 cm / 5.6 deg, depth only: the dense stage alone from
// the identity stops 14 mm along the bench where as much depth agrees, but the surfaces fit it far worse than the
// pose (chi-square hundreds higher): a search that stopped short, not a rival.
TEST(Recalibrator, ASearchThatStoppedShortIsNoRival) {
  const DepthOnlyCell cell = depth_only_cell(1024, sim::random_bump({0.0, 0.20, 0.0, deg_to_rad(10.0)}, 1024), {});
  const RecalibrationResult r = Recalibrator(cell.model).recalibrate(cell.current);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, cell.truth), 0.001);
  ASSERT_TRUE(r.second_search);
  EXPECT_GT(r.second_search_distance_m, 2 * r.tolerance.translation_m);
  EXPECT_GT(r.second_search_chi_square_increase, VerdictThresholds{}.rival_chi_square_increase);
  EXPECT_FALSE(r.second_search_agrees);
}

// Procedural cell 1032 has a pegboard (holes every 22 mm): from the identity, depth alone lands a period off. A
// restart displaced along the weakest direction ends a period over, where the bench, the shelf and the objects fit
// far better (chi-square hundreds lower): the dense stage runs again from there and that pose, the true one, is
// accepted.
TEST(Recalibrator, APegboardPeriodOffGivesWayToTheRestartThatFitsBetter) {
  const DepthOnlyCell cell = depth_only_cell(1032, sim::random_bump({0.0, 0.20, 0.0, deg_to_rad(10.0)}, 1032), {});
  const RecalibrationResult r = Recalibrator(cell.model).recalibrate(cell.current);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, cell.truth), 0.001);
}

// Procedural cell 1035: a bare bench (a slab on legs, one corner in view) shifted 13 cm on the floor. The pose from
// the identity is right, a restart ends 24 mm along the bench where the surfaces fit about as well, and the dense
// stage from there is not accepted either: two poses explain the frames, and without keypoints neither is taken.
TEST(Recalibrator, TwoPosesThatFitAlikeAreAmbiguousWithoutKeypoints) {
  const DepthOnlyCell cell = depth_only_cell(1035, {}, sim::random_bench_shift(1035));
  RecalibrationOptions options;
  options.verdict.tolerance = {0.005, 0.25};
  const RecalibrationResult r = Recalibrator(cell.model, options).recalibrate(cell.current);
  EXPECT_FALSE(r.accepted) << "accepted " << 1e3 * translation_error_m(r.T_reference_current, cell.truth)
                           << " mm from the truth";
  EXPECT_EQ(r.reason, RejectReason::kAmbiguous) << r.explanation;
}

// Procedural cell 1037: a low bench seen from 2.45 m, mostly floor in view, shifted 5.6 cm and turned 2 deg in its
// own plane. Depth alone, the whole frame fits a pose 4 cm off the bench's (the bench top stays a plane; its edges
// and objects pass for moved objects), which a cell that needs only 5 mm / 0.25 deg would let through; the bench
// alone fits another pose far better. In auto mode the bench alone is then registered, and its pose is the right
// one; forced to camera-moved, the whole frame's pose is refused.
TEST(Recalibrator, ABenchShiftedUnderACameraThatSeesMostlyTheRoomIsFollowedNotTakenForTheRoomsPose) {
  const DepthOnlyCell cell = depth_only_cell(1037, {}, sim::random_bench_shift(1037));
  RecalibrationOptions loose;
  loose.verdict.tolerance = PoseTolerance{0.005, 0.25};
  const RecalibrationResult followed = Recalibrator(cell.model, loose).recalibrate(cell.current);
  ASSERT_TRUE(followed.accepted) << to_string(followed.reason) << ": " << followed.explanation;
  EXPECT_EQ(followed.mode, MotionMode::kBenchMoved);
  EXPECT_LT(translation_error_m(followed.T_reference_current, cell.truth), 0.002);
  EXPECT_LT(rotation_error_deg(followed.T_reference_current, cell.truth), 0.1);

  loose.mode = MotionMode::kCameraMoved;
  const RecalibrationResult forced = Recalibrator(cell.model, loose).recalibrate(cell.current);
  EXPECT_FALSE(forced.accepted) << "accepted " << 1e3 * translation_error_m(forced.T_reference_current, cell.truth)
                                << " mm from the truth";
  // Refused as the bench fitting another pose, or, where the searches end up lost and the frames' geometry gives
  // a start of its own, as a refinement that does not settle: never as the room's pose.
  EXPECT_TRUE(forced.reason == RejectReason::kDisagreement || forced.reason == RejectReason::kNotConverged)
      << to_string(forced.reason) << ": " << forced.explanation;
}

// Procedural cell 1003: the bench shifted 18.5 cm and turned 9.3 deg, depth only. The room decides nothing (its
// floor agrees after a slide along it too), the whole frame finds the room's pose, the bench alone another: the
// bench's pose is found from there and accepted at the default 1 mm / 0.05 deg.
TEST(Recalibrator, ALargeBenchShiftWithoutIrIsFoundFromTheBenchAlone) {
  const DepthOnlyCell cell = depth_only_cell(1003, {}, sim::random_bench_shift(1003));
  const RecalibrationResult r = Recalibrator(cell.model).recalibrate(cell.current);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_EQ(r.mode, MotionMode::kBenchMoved);
  EXPECT_GT(cell.truth.translation().norm(), 0.1);
  EXPECT_LT(translation_error_m(r.T_reference_current, cell.truth), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, cell.truth), 0.05);
}

// Procedural cell 1007: the bench shifted 17 cm and turned 9 deg, depth only. The wider basin pairs only the
// current points the reference camera saw: the rest of the bench, pushed into view, would otherwise pair with the
// reference's outline and drag the start off (it was refused as `disagreement` 72 cm off).
TEST(Recalibrator, TheWiderBasinPairsOnlyWhatBothFramesSaw) {
  const DepthOnlyCell cell = depth_only_cell(1007, {}, sim::random_bench_shift(1007));
  const RecalibrationResult r = Recalibrator(cell.model).recalibrate(cell.current);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_TRUE(r.wide_stage);
  EXPECT_LT(translation_error_m(r.T_reference_current, cell.truth), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, cell.truth), 0.05);
}

// Preparing the searches ahead (as a monitor does at start) changes when the targets are made, not what they give.
TEST(Recalibrator, SearchesPreparedAheadGiveTheSameResult) {
  const DepthOnlyCell cell = depth_only_cell(1007, {}, sim::random_bench_shift(1007));
  const RecalibrationResult lazy = Recalibrator(cell.model).recalibrate(cell.current);
  const Recalibrator ready(cell.model);
  ready.prepare_searches();
  const RecalibrationResult prepared = ready.recalibrate(cell.current);
  EXPECT_EQ(prepared.accepted, lazy.accepted);
  EXPECT_EQ(prepared.T_reference_current.matrix(), lazy.T_reference_current.matrix());
}

// The verdict on a pose given from outside: the truth of a bump the frames pin is accepted as it is; 3 cm off it,
// the depth disagrees.
TEST(Recalibrator, AGivenPoseIsJudgedWithoutSearching) {
  const auto s = make_pipeline_scenario("camera-bump", "x10", 7);
  const Recalibrator recalibrator(s.reference);
  const RecalibrationResult truth = recalibrator.judge_pose(s.current(), s.truth());
  ASSERT_TRUE(truth.accepted) << to_string(truth.reason) << ": " << truth.explanation;
  EXPECT_EQ(truth.T_reference_current.matrix(), s.truth().matrix());
  EXPECT_LE(truth.translation_bound_m, truth.tolerance.translation_m);
  const Eigen::Isometry3d off = Eigen::Translation3d(0.03, 0, 0) * s.truth();
  const RecalibrationResult wrong = recalibrator.judge_pose(s.current(), off);
  EXPECT_FALSE(wrong.accepted);
  EXPECT_EQ(wrong.T_reference_current.matrix(), off.matrix());
}

// The empty table pushed by hand, judged at its true pose in bench-moved mode: its bare top cannot pin a slide
// along it even there, so no search could be blamed for the refusal.
TEST(Recalibrator, TheTruthOfABareTableIsNotPinnedEither) {
  const auto s = make_pipeline_scenario("no-people", "", 3);
  const RecalibrationResult r = Recalibrator(s.reference).judge_pose(s.current(), s.truth(), MotionMode::kBenchMoved);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::kDegenerate) << r.explanation;
  EXPECT_GT(r.translation_bound_m, r.tolerance.translation_m);
}

// Nothing moved (the monitor started a recalibration for a person walking by): the change found is within the
// pose's own uncertainty, so the calibration is kept exactly as it was.
TEST(Recalibrator, AnUnmovedCellKeepsItsCalibration) {
  const auto s = make_pipeline_scenario("people", "", 3);
  ASSERT_LT(s.truth().translation().norm(), 1e-9);
  const RecalibrationResult r = Recalibrator(s.reference).recalibrate(s.current());
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_TRUE(r.unchanged) << r.explanation;
  EXPECT_EQ(r.T_reference_current.matrix(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(r.T_world_camera.matrix(), s.reference->calibration().T_world_camera.matrix());
}

}  // namespace
}  // namespace recal
