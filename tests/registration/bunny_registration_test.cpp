// Every method on the Stanford bunny clouds of PCL's test data (../shared/data/pcl_bunny): a known transform of
// bunny.pcd (forward, inverse, perturbed starts, 1 and 2 threads) and the bun0 -> bun4 pair against the ground truth
// stated in PCL's tests (SOURCE.md).
#include <gtest/gtest.h>

#include <cstring>

#include "recal/io/point_cloud_io.hpp"
#include "recal/registration/registration.hpp"
#include "support/test_data.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

const std::vector<RegistrationMethod> kAllMethods = {RegistrationMethod::kIcp, RegistrationMethod::kNicp,
                                                     RegistrationMethod::kGicp, RegistrationMethod::kNdt,
                                                     RegistrationMethod::kSymmetric};

RegistrationSettings bunny_settings(RegistrationMethod method) {
  RegistrationSettings s;
  s.method = method;
  s.max_correspondence_distance_m = 0.05;  // the bunny is 15 cm across
  s.criteria.max_iterations = 100;
  s.normals.k = 10;                        // 397 points: small neighbourhoods
  s.ndt.resolution_m = 0.05;
  return s;
}

// Same points moved: the answer is exact for the correspondence methods. NDT scores points against cell Gaussians,
// whose optimum sits slightly off the truth on a cloud this sparse.
double translation_tolerance_m(RegistrationMethod m) { return m == RegistrationMethod::kNdt ? 2e-3 : 1e-6; }
double rotation_tolerance_deg(RegistrationMethod m) { return m == RegistrationMethod::kNdt ? 1.0 : 1e-4; }

// The study's bunny test moved the cloud along x and rotated it; this is a 2 cm, 10 degree motion about a skew axis.
const Eigen::Isometry3d kMotion =
    make_pose(Eigen::Vector3d(0.3, 1.0, 0.2), deg_to_rad(10.0), Eigen::Vector3d(0.02, -0.01, 0.0067));

TEST(BunnyRegistration, EveryMethodRecoversAKnownMotionForwardAndInverse) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  ASSERT_EQ(bunny.size(), 397u);
  const PointCloud moved = transformed(bunny, kMotion.inverse());  // T_bunny_moved = kMotion
  for (RegistrationMethod method : kAllMethods) {
    const RegistrationResult forward = register_clouds(moved, bunny, bunny_settings(method));
    EXPECT_EQ(forward.status, RegistrationStatus::kConverged) << to_string(method);
    EXPECT_LT(translation_distance_m(forward.T_target_source, kMotion), translation_tolerance_m(method))
        << to_string(method);
    EXPECT_LT(rad_to_deg(rotation_distance_rad(forward.T_target_source, kMotion)), rotation_tolerance_deg(method))
        << to_string(method);
    const RegistrationResult inverse = register_clouds(bunny, moved, bunny_settings(method));
    EXPECT_EQ(inverse.status, RegistrationStatus::kConverged) << to_string(method);
    EXPECT_LT(translation_distance_m(inverse.T_target_source, kMotion.inverse()), translation_tolerance_m(method))
        << to_string(method);
    EXPECT_LT(rad_to_deg(rotation_distance_rad(inverse.T_target_source, kMotion.inverse())),
              rotation_tolerance_deg(method))
        << to_string(method);
  }
}

TEST(BunnyRegistration, EveryMethodConvergesFromPerturbedStarts) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  const PointCloud moved = transformed(bunny, kMotion.inverse());
  for (RegistrationMethod method : kAllMethods) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Eigen::Isometry3d start = kMotion * testing::random_motion(0.01, 5.0, seed);
      const RegistrationResult r = register_clouds(moved, bunny, bunny_settings(method), start);
      EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(method) << " seed " << seed;
      EXPECT_LT(translation_distance_m(r.T_target_source, kMotion), translation_tolerance_m(method))
          << to_string(method) << " seed " << seed;
    }
  }
}

TEST(BunnyRegistration, OneAndTwoThreadsAgreeBitwise) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  const PointCloud moved = transformed(bunny, kMotion.inverse());
  for (RegistrationMethod method : kAllMethods) {
    RegistrationSettings one = bunny_settings(method), two = one;
    one.normals.num_threads = 1;
    two.num_threads = two.normals.num_threads = 2;
    two.min_points_per_thread = 1;  // two threads on the 397-point bunny too
    const RegistrationResult a = register_clouds(moved, bunny, one);
    const RegistrationResult b = register_clouds(moved, bunny, two);
    EXPECT_EQ(a.iterations, b.iterations) << to_string(method);
    EXPECT_EQ(0, std::memcmp(a.T_target_source.data(), b.T_target_source.data(), sizeof(double) * 16))
        << to_string(method);
    EXPECT_EQ(0, std::memcmp(a.covariance.data(), b.covariance.data(), sizeof(double) * 36)) << to_string(method);
  }
}

TEST(BunnyRegistration, Bun0OntoBun4MatchesPclsGroundTruth) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  bun0.normals.clear();  // estimate both clouds' normals the same way
  const Eigen::Isometry3d truth = testing::pcl_bun0_to_bun4();
  // Two views of the bunny overlap partly: trimmed ICP keeps the best 70 % of the pairs. From the identity, 34 degrees
  // away, every correspondence method lands within a millimetre and a degree of PCL's ground truth, which itself
  // leaves a 3.5 mm median gap between the scans.
  for (RegistrationMethod method : {RegistrationMethod::kIcp, RegistrationMethod::kNicp, RegistrationMethod::kGicp,
                                    RegistrationMethod::kSymmetric}) {
    RegistrationSettings s = bunny_settings(method);
    s.rejection.trimmed_keep_fraction = 0.7;
    s.criteria.max_iterations = 200;
    s.criteria.max_similar_iterations = 10;  // trimming lets the pair set flicker at the optimum
    const RegistrationResult r = register_clouds(bun0, bun4, s);
    EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(method) << " " << to_string(r.criterion);
    EXPECT_LT(translation_distance_m(r.T_target_source, truth), 1.5e-3) << to_string(method);
    EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, truth)), 1.5) << to_string(method);
    EXPECT_LT(r.inlier_rmse_m, 3.5e-3) << to_string(method);
  }
}

// Only an optimum can be degenerate. GICP from the identity on the bunny turned 30 degrees about z (gate 10 cm) does
// not find one within 50 iterations: it ends about 34 mm RMS from its pairs, where those pairs leave a direction
// free. That run spent its budget; reporting it `degenerate` would send the user after the scene's geometry.
TEST(BunnyRegistration, ARunOutOfIterationsFarFromAnOptimumIsMaxIterationsNotDegenerate) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  const Eigen::Isometry3d turn = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(30.0), Eigen::Vector3d::Zero());
  const PointCloud turned = transformed(bunny, turn);
  RegistrationSettings s;
  s.method = RegistrationMethod::kGicp;
  s.max_correspondence_distance_m = 0.1;
  s.criteria.max_iterations = 50;
  const RegistrationResult r = register_clouds(bunny, turned, s);
  EXPECT_EQ(r.status, RegistrationStatus::kMaxIterations);
  EXPECT_EQ(r.criterion, StopCriterion::kMaxIterations);
  EXPECT_EQ(r.iterations, 50);
  EXPECT_GT(r.inlier_rmse_m, 0.02);
  EXPECT_GT(r.degeneracy.degenerate_dofs, 0);  // what the report finds there, and what used to relabel the run
  EXPECT_FALSE(r.ok());
}

TEST(BunnyRegistration, NdtThatWalksOffTheSparseBunnyReportsDiverged) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  // 15 degrees and 3 cm from the identity start, 10 cm cells. With a step bound of 10 cm of data displacement (on a
  // bunny 6 cm in RMS radius, rotations of up to 90 degrees a step) the estimate swings onto another side of the
  // sparse cloud and settles 52 degrees from the truth; nothing but the default bound stops it.
  const Eigen::Isometry3d motion =
      make_pose(Eigen::Vector3d(1, 2, -1).normalized(), deg_to_rad(15.0), Eigen::Vector3d(0.02, -0.015, 0.015));
  const PointCloud moved = transformed(bunny, motion.inverse());
  RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
  s.ndt.resolution_m = 0.1;
  s.criteria.max_iterations = 30;
  s.ndt.step_size_m = 0.1;
  const RegistrationResult guarded = register_clouds(moved, bunny, s);
  EXPECT_EQ(guarded.status, RegistrationStatus::kDiverged);
  EXPECT_EQ(guarded.criterion, StopCriterion::kAbsoluteTransformation);
  EXPECT_FALSE(guarded.ok());
  RegistrationSettings unbounded = s;
  unbounded.ndt.divergence_rotation_deg.reset();
  unbounded.ndt.divergence_extent_fraction.reset();
  const RegistrationResult walked = register_clouds(moved, bunny, unbounded);
  EXPECT_NE(walked.status, RegistrationStatus::kDiverged);
  EXPECT_GT(rad_to_deg(rotation_distance_rad(walked.T_target_source, motion)), 45.0);
  // The default step bound keeps the same start in its basin: it converges to the optimum of 10 cm cells (5 mm and
  // 2 degrees from the truth on a 15 cm bunny), and a bound the criteria set replaces the default one.
  s.ndt.step_size_m = NdtOptions{}.step_size_m;
  const RegistrationResult good = register_clouds(moved, bunny, s);
  EXPECT_EQ(good.status, RegistrationStatus::kConverged);
  EXPECT_LT(translation_distance_m(good.T_target_source, motion), 5e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(good.T_target_source, motion)), 2.0);
  s.criteria.max_rotation_from_initial_deg = 5.0;
  EXPECT_EQ(register_clouds(moved, bunny, s).status, RegistrationStatus::kDiverged);
}

// NDT from coarse to fine cells (Magnusson 2009): 10 cm cells pull the estimate into the basin, 5 and 2 cm cells
// refine it. On this sparse cloud (397 points) a 2 cm cell needs 3 points to get a Gaussian; with the usual 5 most
// cells go without one and the score's optimum shifts (0.3 mm, 0.14 degrees).
RegistrationSettings bunny_ndt_coarse_to_fine() {
  RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
  s.max_correspondence_distance_m = 1.0;
  s.criteria.max_iterations = 50;
  s.ndt.min_points_per_voxel = 3;
  for (double cell_m : {0.1, 0.05, 0.02}) s.schedule.push_back(ScheduleLevel(0, std::nullopt, std::nullopt, cell_m));
  return s;
}

TEST(BunnyRegistration, NdtFromCoarseToFineCellsRecoversTheMovedBunnyToATenthOfADegree) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  // 5 degrees about z and 2 cm along x, from the identity.
  const Eigen::Isometry3d motion = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(5.0), Eigen::Vector3d(0.02, 0, 0));
  const PointCloud moved = transformed(bunny, motion.inverse());
  const RegistrationResult r = register_clouds(moved, bunny, bunny_ndt_coarse_to_fine());
  EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(r.criterion);
  EXPECT_LT(translation_distance_m(r.T_target_source, motion), 1e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, motion)), 0.1);
  EXPECT_LE(r.iterations, 30);
  // One level of 10 cm cells, a cell two thirds of the bunny: its score's optimum lies millimetres off.
  RegistrationSettings coarse = bunny_settings(RegistrationMethod::kNdt);
  coarse.ndt.resolution_m = 0.1;
  const RegistrationResult biased = register_clouds(moved, bunny, coarse);
  EXPECT_EQ(biased.status, RegistrationStatus::kConverged);
  EXPECT_GT(translation_distance_m(biased.T_target_source, motion), 2e-3);
}

TEST(BunnyRegistration, NdtFromCoarseToFineCellsBringsBun0OntoBun4WithinItsGroundTruthGap) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  const Eigen::Isometry3d truth = testing::pcl_bun0_to_bun4();
  // From the identity, 34 degrees away. The correspondence methods with trimming land 0.2-1 mm and 0.8-1.1 degrees
  // from PCL's ground truth (Bun0OntoBun4MatchesPclsGroundTruth), the ground truth's own gap.
  const RegistrationResult r = register_clouds(bun0, bun4, bunny_ndt_coarse_to_fine());
  EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(r.criterion);
  EXPECT_LT(translation_distance_m(r.T_target_source, truth), 1.5e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, truth)), 1.0);
  EXPECT_EQ(r.degeneracy.degenerate_dofs, 0);
}

TEST(BunnyRegistration, NdtOnOneLevelOfCellsTurnsBun0AllTheWayOntoBun4) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  const Eigen::Isometry3d truth = testing::pcl_bun0_to_bun4();
  // From the identity, 34 degrees away, one level of 2.5, 5 or 10 cm cells ends where the same level ends when it
  // starts at the truth: the optimum of that level's score, whose offset from the truth grows with the cells
  // (2.6 mm / 1.9, 3.3 mm / 2.1 and 6.8 mm / 5.8 degrees).
  for (double cell_m : {0.025, 0.05, 0.1}) {
    RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
    s.max_correspondence_distance_m = 1.0;
    s.criteria.max_iterations = 50;
    s.ndt.resolution_m = cell_m;
    const RegistrationResult from_identity = register_clouds(bun0, bun4, s);
    const RegistrationResult from_truth = register_clouds(bun0, bun4, s, truth);
    EXPECT_EQ(from_identity.status, RegistrationStatus::kConverged) << cell_m;
    EXPECT_LT(translation_distance_m(from_identity.T_target_source, from_truth.T_target_source), 1e-4) << cell_m;
    EXPECT_LT(rad_to_deg(rotation_distance_rad(from_identity.T_target_source, from_truth.T_target_source)), 0.01)
        << cell_m;
    EXPECT_LT(rad_to_deg(rotation_distance_rad(from_identity.T_target_source, truth)), 6.0) << cell_m;
  }
}

TEST(BunnyRegistration, NdtThatStopsShortOfBun4SaysNotConvergedRatherThanDegenerate) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  // One level of 3 cm cells from the identity: the score flattens out 11 degrees into the 34 degree turn. The
  // bunny's geometry pins every direction down; the score does not, so this is no minimum.
  RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
  s.max_correspondence_distance_m = 1.0;
  s.criteria.max_iterations = 50;
  s.ndt.resolution_m = 0.03;
  const RegistrationResult r = register_clouds(bun0, bun4, s);
  ASSERT_GT(rad_to_deg(rotation_distance_rad(r.T_target_source, testing::pcl_bun0_to_bun4())), 20.0);
  EXPECT_EQ(r.status, RegistrationStatus::kNotConverged) << to_string(r.status);
  EXPECT_EQ(r.degeneracy.degenerate_dofs, 0);
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace recal
