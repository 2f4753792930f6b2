#include "recal/lab/study_keypoint_icp.hpp"

#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/scenario.hpp"

namespace recal {
namespace {

struct Prepared {
  sim::ScenarioResult scenario;
  KeypointFrame reference, current;
};

// The study's detector (SURF) on a simulated phase-3 case.
Prepared prepare(const std::string& name, const std::string& variant) {
  Prepared p{sim::make_scenario(name, variant, 1), {}, {}};
  KeypointRegistrationOptions options;
  options.features = parse_feature_config("surf");
  const KeypointRegistration registration(options);
  p.reference = registration.prepare(p.scenario.reference.frames.at(0).frame, p.scenario.reference.calibration);
  p.current = registration.prepare(p.scenario.current.frames.at(0).frame, p.scenario.current.calibration);
  return p;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rad_to_deg(rotation_distance_rad(a, b));
}

// ICP on the keypoint clouds converges from the identity to near the truth for small motions, as in the study, and
// stops by one of the study's criteria within its 100 iterations; recal's RANSAC stage is more accurate on the same
// keypoints.
TEST(StudyKeypointIcp, ConvergesNearTheTruthAndRecalsMethodIsCloser) {
  for (const auto& [name, variant] : std::vector<std::pair<std::string, std::string>>{
           {"keypoints-x", "5"}, {"keypoints-rotation", "small"}, {"keypoints-z", "11"}}) {
    SCOPED_TRACE(name + " " + variant);
    const Prepared p = prepare(name, variant);
    const StudyKeypointIcpResult icp = study_keypoint_icp(p.reference, p.current);
    ASSERT_TRUE(icp.converged()) << to_string(icp.registration.status);
    EXPECT_LE(icp.registration.iterations, 100);
    EXPECT_GT(icp.reference_points, 100u);
    const Eigen::Isometry3d& truth = p.scenario.T_reference_current;
    const double icp_t = translation_distance_m(icp.T_reference_current, truth);
    EXPECT_LT(icp_t, 0.01);
    EXPECT_LT(rotation_error_deg(icp.T_reference_current, truth), 1.0);
    // The study's MSE (eq. 32) is of the order it reported for these cases (1e-4 to 1e-3 m^2): sparse keypoints of
    // two frames are different points of the same surfaces.
    EXPECT_LT(icp.registration.mse_m2, 5e-3);

    KeypointRegistrationOptions options;
    options.features = parse_feature_config("surf");
    const KeypointRegistrationResult recal = KeypointRegistration(options).estimate(p.reference, p.current);
    ASSERT_TRUE(recal.ok());
    EXPECT_LT(translation_distance_m(recal.T_reference_current, truth), icp_t);
  }
}

TEST(StudyKeypointIcp, NicpRunsWithNormalsOfTheKeypointCloud) {
  const Prepared p = prepare("keypoints-rotation", "medium");
  StudyKeypointIcpOptions options;
  options.method = RegistrationMethod::kNicp;
  const StudyKeypointIcpResult nicp = study_keypoint_icp(p.reference, p.current, options);
  EXPECT_NE(nicp.registration.status, RegistrationStatus::kTooFewCorrespondences);
  EXPECT_GT(nicp.registration.iterations, 0);
  EXPECT_LE(nicp.registration.iterations, 100);
}

TEST(StudyKeypointIcp, FloorCutAndBadInput) {
  const Prepared p = prepare("keypoints-x", "10");
  StudyKeypointIcpOptions no_cut;
  no_cut.floor_below_world_z_m.reset();
  EXPECT_EQ(study_keypoint_icp(p.reference, p.current, no_cut).reference_points, p.reference.points.size());
  StudyKeypointIcpOptions everything_cut;
  everything_cut.floor_below_world_z_m = 100.0;  // every point is "below the floor"
  const StudyKeypointIcpResult none = study_keypoint_icp(p.reference, p.current, everything_cut);
  EXPECT_EQ(none.reference_points, 0u);
  EXPECT_FALSE(none.converged());
  StudyKeypointIcpOptions gicp;
  gicp.method = RegistrationMethod::kGicp;
  EXPECT_THROW(study_keypoint_icp(p.reference, p.current, gicp), Error);
}

}  // namespace
}  // namespace recal
