#include "recal/features/keypoint_registration.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "support/test_data.hpp"
#include "synthetic_scene.hpp"

namespace recal {
namespace {

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rad_to_deg(rotation_distance_rad(a, b));
}

KeypointRegistrationOptions options_for(const std::string& spec, CorrespondenceSource source) {
  KeypointRegistrationOptions options;
  options.features = parse_feature_config(spec);
  options.source = source;
  return options;
}

// A bumped camera in the simulated work cell: the pose comes back to within a few millimetres and a tenth of a
// degree, with every correspondence source and the study's detector (SURF) as well as ORB.
TEST(KeypointRegistration, RecoversAKnownBumpInASimulatedWorkCell) {
  const std::vector<testing::TexturedPlane> cell = testing::work_cell();
  const Eigen::Isometry3d T_world_reference = testing::overhead_camera();
  const Eigen::Isometry3d bump = make_pose_rpy(deg_to_rad(1.5), deg_to_rad(-2.0), deg_to_rad(1.0),
                                               Eigen::Vector3d(0.03, -0.02, 0.015));
  const Eigen::Isometry3d T_world_current = T_world_reference * bump;
  const Calibration calibration = testing::work_cell_calibration(T_world_reference);
  const Frame reference = testing::render(cell, calibration, T_world_reference, 1, 1.0);
  const Frame current = testing::render(cell, calibration, T_world_current, 2, 1.0);
  for (const std::string spec : {"orb", "surf", "fast+brief"}) {
    for (const CorrespondenceSource source : {CorrespondenceSource::kDescriptorMatches, CorrespondenceSource::kFlowTracks}) {
      SCOPED_TRACE(spec + " " + to_string(source));
      const KeypointRegistration registration(options_for(spec, source));
      const KeypointFrame prepared = registration.prepare(reference, calibration);
      EXPECT_GT(prepared.points.size(), 100u);
      const KeypointRegistrationResult result = registration.estimate(prepared, current, calibration);
      ASSERT_TRUE(result.ok()) << to_string(result.status);
      EXPECT_LT(translation_distance_m(result.T_reference_current, bump), 0.003);
      EXPECT_LT(rotation_error_deg(result.T_reference_current, bump), 0.1);
      EXPECT_GT(result.inlier_count(), 50);
      EXPECT_LE(result.inlier_count(), result.matched);
      EXPECT_LT(result.inlier_rmse_m, result.inlier_threshold_m);
      EXPECT_GT(result.timings.total_ms, 0.0);
      // Inliers index the correspondences, and the pose maps each inlier's current point onto its reference point.
      for (std::uint32_t i : result.inliers) {
        const KeypointCorrespondence& c = result.correspondences.at(i);
        EXPECT_LT((result.T_reference_current * c.p_current - c.p_reference).norm(), 0.02);
      }
    }
  }
}

// The reference is computed once and serves every later frame; the answer does not depend on whether the current
// frame was prepared separately.
TEST(KeypointRegistration, PrecomputedReferenceServesManyFrames) {
  const std::vector<testing::TexturedPlane> cell = testing::work_cell();
  const Eigen::Isometry3d T_world_reference = testing::overhead_camera();
  const Calibration calibration = testing::work_cell_calibration(T_world_reference);
  const KeypointRegistration registration;
  const KeypointFrame reference = registration.prepare(testing::render(cell, calibration, T_world_reference, 3), calibration);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d bump = make_pose(Eigen::Vector3d(k, 1, 0.5), deg_to_rad(0.5 + k), Eigen::Vector3d(0.01 * k, 0.01, 0));
    const Frame current = testing::render(cell, calibration, T_world_reference * bump, 10 + k, 1.0);
    const KeypointRegistrationResult direct = registration.estimate(reference, current, calibration);
    const KeypointRegistrationResult prepared = registration.estimate(reference, registration.prepare(current, calibration));
    ASSERT_TRUE(direct.ok());
    ASSERT_TRUE(prepared.ok());
    EXPECT_TRUE(direct.T_reference_current.isApprox(prepared.T_reference_current, 1e-12));
    EXPECT_EQ(direct.inliers, prepared.inliers);
    EXPECT_LT(translation_distance_m(direct.T_reference_current, bump), 0.003);
  }
}

// Frames with nothing in common must fail with a status, never return a pose.
TEST(KeypointRegistration, UnrelatedOrEmptyFramesFailWithAStatus) {
  const std::vector<testing::TexturedPlane> cell = testing::work_cell();
  const Eigen::Isometry3d T_world_camera = testing::overhead_camera();
  const Calibration calibration = testing::work_cell_calibration(T_world_camera);
  const KeypointRegistration registration;
  const KeypointFrame reference = registration.prepare(testing::render(cell, calibration, T_world_camera, 4), calibration);

  std::vector<testing::TexturedPlane> other = cell;  // same geometry, different textures
  other[0].texture = testing::procedural_texture(1024, 99);
  other[1].texture = testing::procedural_texture(1024, 98);
  const KeypointRegistrationResult unrelated =
      registration.estimate(reference, testing::render(other, calibration, T_world_camera, 5), calibration);
  EXPECT_FALSE(unrelated.ok());

  Frame blank = testing::render(cell, calibration, T_world_camera, 6);
  std::fill(blank.ir->pixels.begin(), blank.ir->pixels.end(), 1000);  // a featureless image
  const KeypointRegistrationResult empty = registration.estimate(reference, blank, calibration);
  EXPECT_EQ(empty.status, KeypointRegistrationStatus::kTooFewKeypoints);

  Frame no_depth = testing::render(cell, calibration, T_world_camera, 7);
  std::fill(no_depth.depth.pixels.begin(), no_depth.depth.pixels.end(), 0);  // keypoints, but nothing to lift
  EXPECT_EQ(registration.estimate(reference, no_depth, calibration).status, KeypointRegistrationStatus::kTooFewKeypoints);
}

TEST(KeypointRegistration, BadInputIsAnError) {
  const Calibration calibration = testing::work_cell_calibration(Eigen::Isometry3d::Identity());
  const KeypointRegistration registration;
  Frame frame;
  frame.depth = DepthImage(calibration.camera.width, calibration.camera.height, 1000);
  EXPECT_THROW(registration.prepare(frame, calibration), Error);  // no IR, no colour
  frame.ir = IrImage(100, 100, 5);
  EXPECT_THROW(registration.prepare(frame, calibration), Error);  // IR of another size
  frame.ir = IrImage(calibration.camera.width, calibration.camera.height, 5);
  frame.depth = DepthImage(10, 10);
  EXPECT_THROW(registration.prepare(frame, calibration), Error);  // depth of another size
  KeypointRegistrationOptions bad;
  bad.min_inliers = 2;
  EXPECT_THROW(KeypointRegistration{bad}, Error);
  bad = KeypointRegistrationOptions{};
  bad.noise_scale = 0;
  EXPECT_THROW(KeypointRegistration{bad}, Error);
  EXPECT_THROW(correspondence_source_from_string("icp"), Error);
  KeypointRegistrationOptions flow;
  flow.source = CorrespondenceSource::kFlowTracks;
  const KeypointRegistration tracker(flow);
  const KeypointFrame prepared = tracker.prepare(testing::render(testing::work_cell(), calibration, testing::overhead_camera(), 8), calibration);
  EXPECT_THROW(tracker.estimate(prepared, prepared), Error);  // flow needs the current Frame
}

// Real RGB-D data with ground truth (colour registered to depth, so colour stands in for IR).
struct RealPair {
  std::string dataset;
  int reference, current;
  double max_translation_m, max_rotation_deg;
};

class KeypointRegistrationOnRealData : public ::testing::TestWithParam<RealPair> {};

TEST_P(KeypointRegistrationOnRealData, AgreesWithTheGroundTruth) {
  const RealPair& pair = GetParam();
  RECAL_SHARED_DATA_OR_SKIP(input, pair.dataset);
  const testing::TempDir scratch;
  import_dataset(input, scratch / "recording");
  const RecordingReader recording(scratch / "recording");
  const std::optional<GroundTruth> truth = recording.ground_truth();
  ASSERT_TRUE(truth.has_value());
  const Eigen::Isometry3d T_truth = truth->find(pair.reference)->T_world_camera.inverse() *
                                    truth->find(pair.current)->T_world_camera;
  const Frame reference = recording.read_frame(pair.reference);
  const Frame current = recording.read_frame(pair.current);
  for (const std::string spec : {"orb", "surf"}) {
    for (const CorrespondenceSource source : {CorrespondenceSource::kDescriptorMatches, CorrespondenceSource::kFlowTracks}) {
      SCOPED_TRACE(spec + " " + to_string(source));
      const KeypointRegistration registration(options_for(spec, source));
      const KeypointRegistrationResult result =
          registration.estimate(registration.prepare(reference, recording.calibration()), current, recording.calibration());
      ASSERT_TRUE(result.ok()) << to_string(result.status);
      EXPECT_LT(translation_distance_m(result.T_reference_current, T_truth), pair.max_translation_m);
      EXPECT_LT(rotation_error_deg(result.T_reference_current, T_truth), pair.max_rotation_deg);
      EXPECT_GT(result.inlier_count(), 50);
    }
  }
}

// TUM fr1_xyz: mocap ground truth rounded to 0.1 mm; the residual ~5 mm is the dataset's depth-to-mocap agreement
// (every detector lands there). Redwood living room 1: synthetic renders with sensor noise, exact trajectory.
INSTANTIATE_TEST_SUITE_P(Datasets, KeypointRegistrationOnRealData,
                         ::testing::Values(RealPair{"tum_fr1_xyz_dvo_pairs/case_1", 0, 1, 0.010, 0.4},
                                           RealPair{"open3d_redwood_livingroom1_sample", 0, 4, 0.012, 0.4}));

}  // namespace
}  // namespace recal
