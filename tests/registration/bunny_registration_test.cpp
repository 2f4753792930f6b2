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
  // SOURCE.md: bun0_to_bun4_groundtruth, a 34.4 degree rotation about +y (given to 6 digits).
  Eigen::Matrix4d M;
  M << 0.825336, 0, -0.564642, 0.037267, 0, 1, 0, 0, 0.564642, 0, 0.825336, 0.038325, 0, 0, 0, 1;
  Eigen::Isometry3d truth(M);
  truth.linear() = nearest_rotation(truth.linear());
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
  // 15 degrees and 3 cm from the identity start. With 3 or 8 cm cells the 397-point bunny leaves few cells with the
  // points a Gaussian needs, and NDT's score keeps rising while the estimate turns away (38 and 56 degrees from the
  // guess, 4-6 cm off at the origin, when nothing stops it).
  const Eigen::Isometry3d motion =
      make_pose(Eigen::Vector3d(1, 2, -1).normalized(), deg_to_rad(15.0), Eigen::Vector3d(0.02, -0.015, 0.015));
  const PointCloud moved = transformed(bunny, motion.inverse());
  for (double cell_m : {0.03, 0.08}) {
    RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
    s.ndt.resolution_m = cell_m;
    s.ndt.min_points_per_voxel = 6;
    s.criteria.max_iterations = 30;
    const RegistrationResult guarded = register_clouds(moved, bunny, s);
    EXPECT_EQ(guarded.status, RegistrationStatus::kDiverged) << cell_m;
    EXPECT_EQ(guarded.criterion, StopCriterion::kAbsoluteTransformation) << cell_m;
    EXPECT_FALSE(guarded.ok()) << cell_m;
    // Without the default bound the same run ends with a status that claims success (or degeneracy) far off.
    s.ndt.divergence_rotation_deg.reset();
    s.ndt.divergence_extent_fraction.reset();
    const RegistrationResult unguarded = register_clouds(moved, bunny, s);
    EXPECT_NE(unguarded.status, RegistrationStatus::kDiverged) << cell_m;
    EXPECT_GT(rad_to_deg(rotation_distance_rad(unguarded.T_target_source, motion)), 30.0) << cell_m;
  }
  // The bound is a default: with 5 cm cells (cells hold enough points) the same start converges to the truth, and a
  // bound the criteria set replaces it.
  RegistrationSettings s = bunny_settings(RegistrationMethod::kNdt);
  s.ndt.min_points_per_voxel = 6;
  s.criteria.max_iterations = 30;
  const RegistrationResult good = register_clouds(moved, bunny, s);

  EXPECT_EQ(good.status, RegistrationStatus::kConverged);
  EXPECT_LT(translation_distance_m(good.T_target_source, motion), 3e-3);
  s.criteria.max_rotation_from_initial_deg = 5.0;
  EXPECT_EQ(register_clouds(moved, bunny, s).status, RegistrationStatus::kDiverged);
}

}  // namespace
}  // namespace recal
