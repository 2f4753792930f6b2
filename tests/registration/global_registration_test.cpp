#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/registration/global_registration.hpp"
#include "recal/registration/registration.hpp"
#include "support/box_scenes.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

// The Stanford scans in ../shared/data/pcl_bunny were taken by a scanner on the +z side of the bunny (about 80% of
// the normals oriented towards +z point away from the bunny's centroid, against 20% for -z).
const Eigen::Vector3f kScannerViewpoint(0, 0, 1);

// Options for the bunny: its scans are sampled every ~6 mm, so the voxel (which sets every neighbourhood) must be
// at least that.
GlobalRegistrationOptions bunny_options() {
  GlobalRegistrationOptions options;
  options.voxel_m = 0.006f;
  options.source_viewpoint = kScannerViewpoint;
  options.target_viewpoint = kScannerViewpoint;
  return options;
}

// `cloud` seen from elsewhere: moved by T, with 1 mm noise and every tenth point missing, so that the two clouds
// do not share their samples.
PointCloud moved_copy(const PointCloud& cloud, const Eigen::Isometry3d& T, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 0.001f);
  PointCloud out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i % 10 == 3) continue;
    out.push_back((T * cloud.points[i].cast<double>()).cast<float>() +
                  Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

// The largest distance [m] between where `estimate` and `truth` put a point of `cloud`: the error that matters
// for the cloud, whatever its distance from the origin (far from it, a small rotation error is a large translation
// error).
double max_displacement_m(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const PointCloud& cloud) {
  double worst = 0;
  for (const Eigen::Vector3f& p : cloud.points) {
    worst = std::max(worst, (estimate * p.cast<double>() - truth * p.cast<double>()).norm());
  }
  return worst;
}

struct LargeMotion {
  const char* name;
  Eigen::Vector3d axis;
  double angle_deg;
  Eigen::Vector3d translation_m;
};

class GlobalRegistrationBunny : public ::testing::TestWithParam<LargeMotion> {};

// The source study's bunny tests reach 4 m and 90 degrees, where ICP without a guess fails; global registration
// must not care how far the clouds are apart.
TEST_P(GlobalRegistrationBunny, RecoversLargeMotionsWithoutAGuess) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const LargeMotion motion = GetParam();
  const Eigen::Isometry3d T = make_pose(motion.axis, deg_to_rad(motion.angle_deg), motion.translation_m);
  const PointCloud source = read_point_cloud(file);
  const PointCloud target = moved_copy(source, T, 17);
  GlobalRegistrationOptions options = bunny_options();
  // The target's scanner moved with it.
  options.target_viewpoint = (T * kScannerViewpoint.cast<double>()).cast<float>();

  const GlobalRegistrationResult forward = register_global(source, target, options);
  ASSERT_TRUE(forward.success()) << to_string(forward.status);
  EXPECT_LT(max_displacement_m(forward.T_target_source, T, source), 0.015);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(forward.T_target_source, T)), 6.0);
  EXPECT_GT(forward.fitness, 0.9);
  EXPECT_GE(forward.num_inliers, 20u);
  EXPECT_LT(forward.log10_false_alarms, -10);

  // And back: target onto source.
  std::swap(options.source_viewpoint, options.target_viewpoint);
  const GlobalRegistrationResult inverse = register_global(target, source, options);
  ASSERT_TRUE(inverse.success()) << to_string(inverse.status);
  EXPECT_LT(max_displacement_m(inverse.T_target_source, T.inverse(), target), 0.015);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(inverse.T_target_source, T.inverse())), 6.0);

  // Nobody says where the scanner was, nor which scale to use: the same, with the scale taken from the clouds and
  // the normals oriented consistently.
  const GlobalRegistrationResult unaided = register_global(source, target);
  ASSERT_TRUE(unaided.success()) << to_string(unaided.status);
  EXPECT_LT(max_displacement_m(unaided.T_target_source, T, source), 0.015);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(unaided.T_target_source, T)), 6.0);
}

// The bunny turned 80 degrees about z, at the origin and metres away from it. With the default options (the scale
// from the clouds, normals oriented consistently) where the clouds sit changes nothing, and the refined pose is the
// same up to the motion. Normals oriented towards the origin of each cloud's frame, a point that does not move with
// the copy, depend on where it sits: 2.6 m along -z there is no consensus (and 2.6 m along x, at a 2 cm scale,
// too few matches).
TEST(GlobalRegistration, ATurnedBunnyIsFoundWhereverItSits) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  const Eigen::Isometry3d turn = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(80.0), Eigen::Vector3d::Zero());
  RegistrationSettings fine;
  fine.method = RegistrationMethod::kNicp;
  fine.max_correspondence_distance_m = 0.018;  // three voxels: the coarse pose is good to about one
  std::optional<Eigen::Isometry3d> refined_at_origin;
  for (const Eigen::Vector3d& placement : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.6, 0, 0),
                                           Eigen::Vector3d(0, 0, -2.6), Eigen::Vector3d(-1.5, 1.5, 1.5)}) {
    const Eigen::Isometry3d T = Eigen::Translation3d(placement) * turn;
    const PointCloud target = transformed(bunny, T);
    const GlobalRegistrationResult coarse = register_global(bunny, target);
    ASSERT_TRUE(coarse.success()) << to_string(coarse.status) << " at " << placement.transpose();
    EXPECT_NEAR(coarse.voxel_m, 0.006, 0.001);
    EXPECT_LT(max_displacement_m(coarse.T_target_source, T, bunny), 0.005) << placement.transpose();
    EXPECT_LT(rad_to_deg(rotation_distance_rad(coarse.T_target_source, T)), 1.0) << placement.transpose();
    const RegistrationResult r = register_clouds(bunny, target, fine, coarse.T_target_source);
    ASSERT_EQ(r.status, RegistrationStatus::kConverged) << placement.transpose();
    const Eigen::Isometry3d refined = Eigen::Translation3d(-placement) * r.T_target_source;
    if (!refined_at_origin) refined_at_origin = refined;
    EXPECT_LT(max_displacement_m(refined, *refined_at_origin, bunny), 1e-5) << placement.transpose();
  }
  GlobalRegistrationOptions towards_origins;
  towards_origins.source_viewpoint = towards_origins.target_viewpoint = Eigen::Vector3f::Zero();
  towards_origins.voxel_m = 0.006f;
  const Eigen::Isometry3d below = Eigen::Translation3d(0, 0, -2.6) * turn;
  EXPECT_EQ(register_global(bunny, transformed(bunny, below), towards_origins).status,
            GlobalRegistrationStatus::kNoConsensus);
  towards_origins.voxel_m = 0.02f;
  const Eigen::Isometry3d aside = Eigen::Translation3d(2.6, 0, 0) * turn;
  EXPECT_EQ(register_global(bunny, transformed(bunny, aside), towards_origins).status,
            GlobalRegistrationStatus::kTooFewMatches);
}

INSTANTIATE_TEST_SUITE_P(
    StudyRange, GlobalRegistrationBunny,
    ::testing::Values(LargeMotion{"x90_1m", Eigen::Vector3d::UnitX(), 90, {1.0, 0, 0}},
                      LargeMotion{"y90_2m", Eigen::Vector3d::UnitY(), 90, {0, 2.0, 0}},
                      LargeMotion{"zminus90_4m", Eigen::Vector3d::UnitZ(), -90, {0, 0, 4.0}},
                      LargeMotion{"diagonal90", Eigen::Vector3d(1, 1, 1), 90, {1.5, -2.0, 0.5}},
                      LargeMotion{"x180_3m", Eigen::Vector3d::UnitX(), 180, {-3.0, 1.0, 0}},
                      LargeMotion{"tilted135", Eigen::Vector3d(0.3, -1, 0.2), 135, {0.5, 0.5, -1.0}}),
    [](const ::testing::TestParamInfo<LargeMotion>& motion) { return std::string(motion.param.name); });

TEST(GlobalRegistration, Bun0OntoBun4MatchesTheGroundTruthCoarsely) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  const GlobalRegistrationResult r = register_global(bun0, bun4, bunny_options());
  ASSERT_TRUE(r.success()) << to_string(r.status);
  // Coarse: the ground truth itself is good to a degree or two (ICP from it settles 1-2 degrees away), and the
  // pose comes from ~100 matched points at 6 mm spacing.
  EXPECT_LT(max_displacement_m(r.T_target_source, testing::pcl_bun0_to_bun4(), bun0), 0.02);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, testing::pcl_bun0_to_bun4())), 5.0);
  // Two views of the bunny 45 degrees apart overlap in most but not all of their surface.
  EXPECT_GT(r.fitness, 0.7);
  EXPECT_LT(r.inlier_rmse_m, 0.006);
}

TEST(GlobalRegistration, Bun0OntoBun4WithoutAViewpointOrAScale) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  const GlobalRegistrationResult r = register_global(bun0, bun4);
  ASSERT_TRUE(r.success()) << to_string(r.status);
  EXPECT_NEAR(r.voxel_m, 0.006, 0.001);  // the scans' spacing
  EXPECT_LT(max_displacement_m(r.T_target_source, testing::pcl_bun0_to_bun4(), bun0), 0.02);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, testing::pcl_bun0_to_bun4())), 5.0);
  EXPECT_GT(r.fitness, 0.7);
}

// The scale kAutoVoxel stands for: the spacing of a sparse scan, or what keeps a dense frame's matching cheap.
TEST(GlobalRegistration, TheDerivedScaleFollowsTheSpacingOrTheSizeOfTheCloud) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  EXPECT_NEAR(auto_voxel_m(read_point_cloud(file)), 0.006, 0.0005);  // 397 points, 6 mm apart
  // The simulated work cell (2 x 2 m bench, panels, boxes) from 1.2 m: 216k points 3 mm apart at full
  // resolution, 13.5k points 12 mm apart at a quarter of it. Both get about 2 cm and keep about 6000 points.
  for (int step : {1, 4}) {
    const PointCloud frame = testing::render(testing::work_cell_scene(), testing::pinhole_camera(step),
                                             testing::bench_camera(), 0.001);
    const float voxel = auto_voxel_m(frame);
    EXPECT_GT(voxel, 0.015f) << step;
    EXPECT_LT(voxel, 0.03f) << step;
    EXPECT_LE(voxel_grid(drop_invalid(frame), voxel).size(), 6600u) << step;
  }
  GlobalRegistrationOptions options;
  options.auto_spacing_factor = 2.0f;
  EXPECT_NEAR(auto_voxel_m(read_point_cloud(file), options), 0.012, 0.001);
}

TEST(GlobalRegistration, DeterministicForASeedAndAnyThreadCount) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  GlobalRegistrationOptions options = bunny_options();
  const GlobalRegistrationResult one = register_global(bun0, bun4, options);
  options.num_threads = 3;
  const GlobalRegistrationResult three = register_global(bun0, bun4, options);
  ASSERT_TRUE(one.success());
  EXPECT_TRUE(one.T_target_source.matrix() == three.T_target_source.matrix());  // bit for bit
  EXPECT_EQ(one.num_matches, three.num_matches);
  EXPECT_EQ(one.num_inliers, three.num_inliers);
  EXPECT_EQ(one.ransac_iterations, three.ransac_iterations);
  EXPECT_EQ(one.fitness, three.fitness);

  // Another seed draws other samples but lands on the same pose, within the coarse accuracy.
  options.ransac.seed = 99;
  const GlobalRegistrationResult other = register_global(bun0, bun4, options);
  ASSERT_TRUE(other.success());
  EXPECT_LT(translation_distance_m(other.T_target_source, one.T_target_source), 0.01);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(other.T_target_source, one.T_target_source)), 5.0);
}

// A 40 x 40 cm height field with a dozen Gaussian bumps of 2-5 cm radius, sampled every 4 mm (10k points): large
// enough that normals, descriptors and matching run on several threads.
PointCloud bumpy_surface() {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> where(-0.2f, 0.2f), size(0.02f, 0.05f), height(-0.04f, 0.06f);
  std::vector<Eigen::Vector4f> bumps;  // x, y, sigma, height
  for (int k = 0; k < 12; ++k) bumps.emplace_back(where(rng), where(rng), size(rng), height(rng));
  PointCloud cloud;
  for (float x = -0.2f; x < 0.2f; x += 0.004f) {
    for (float y = -0.2f; y < 0.2f; y += 0.004f) {
      float z = 0;
      for (const Eigen::Vector4f& b : bumps) {
        const float r2 = (x - b.x()) * (x - b.x()) + (y - b.y()) * (y - b.y());
        z += b.w() * std::exp(-r2 / (2 * b.z() * b.z()));
      }
      cloud.push_back({x, y, z});
    }
  }
  return cloud;
}

TEST(GlobalRegistration, SameResultWithAnyThreadCountOnALargerCloud) {
  const PointCloud source = bumpy_surface();
  const Eigen::Isometry3d T = make_pose_rpy(0.4, -0.2, 1.4, Eigen::Vector3d(0.3, -0.6, 0.2));
  const PointCloud target = moved_copy(source, T, 5);
  GlobalRegistrationOptions options;
  options.voxel_m = 0.01f;
  options.source_viewpoint = Eigen::Vector3f(0, 0, 1);
  options.target_viewpoint = (T * Eigen::Vector3d(0, 0, 1)).cast<float>();
  options.num_threads = 1;
  const GlobalRegistrationResult one = register_global(source, target, options);
  options.num_threads = 2;
  const GlobalRegistrationResult two = register_global(source, target, options);
  ASSERT_TRUE(one.success()) << to_string(one.status);
  ASSERT_GT(one.num_source_points, 1000u);
  EXPECT_LT(max_displacement_m(one.T_target_source, T, source), 0.01);
  EXPECT_TRUE(one.T_target_source.matrix() == two.T_target_source.matrix());
  EXPECT_EQ(one.num_matches, two.num_matches);
  EXPECT_EQ(one.num_inliers, two.num_inliers);
  EXPECT_EQ(one.fitness, two.fitness);
  // The default options too: the derived scale and the consistent orientation, whose graph is searched in parallel.
  GlobalRegistrationOptions defaults;
  const GlobalRegistrationResult unaided_one = register_global(source, target, defaults);
  defaults.num_threads = 2;
  const GlobalRegistrationResult unaided_two = register_global(source, target, defaults);
  ASSERT_TRUE(unaided_one.success()) << to_string(unaided_one.status);
  EXPECT_TRUE(unaided_one.T_target_source.matrix() == unaided_two.T_target_source.matrix());
  EXPECT_EQ(unaided_one.num_matches, unaided_two.num_matches);
}

TEST(GlobalRegistration, PreparedReferenceGivesTheSameResult) {
  RECAL_SHARED_DATA_OR_SKIP(file0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(file4, "pcl_bunny/bun4.pcd");
  const PointCloud bun0 = read_point_cloud(file0);
  const PointCloud bun4 = read_point_cloud(file4);
  const GlobalRegistrationOptions options = bunny_options();
  const FeatureCloud reference = prepare_feature_cloud(bun4, kScannerViewpoint, options);
  EXPECT_EQ(reference.features.size(), reference.cloud.size());
  EXPECT_TRUE(reference.cloud.has_normals());
  const FeatureCloud current = prepare_feature_cloud(bun0, kScannerViewpoint, options);
  const GlobalRegistrationResult prepared = register_global(current, reference, options);
  const GlobalRegistrationResult direct = register_global(bun0, bun4, options);
  ASSERT_TRUE(prepared.success());
  EXPECT_TRUE(prepared.T_target_source.matrix() == direct.T_target_source.matrix());
}

TEST(GlobalRegistration, UnrelatedCloudsAreNoConsensus) {
  // Dense random points in a 10 cm cube: every point gets a descriptor and hundreds of mutual matches exist, but
  // none of them mean anything. A bare inlier count would accept some pose; the significance check must not.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 0.1f);
  PointCloud a, b;
  for (int i = 0; i < 3000; ++i) {
    a.push_back({u(rng), u(rng), u(rng)});
    b.push_back({u(rng), u(rng), u(rng)});
  }
  GlobalRegistrationOptions options;
  options.voxel_m = 0.006f;
  options.ransac.max_iterations = 20000;
  const GlobalRegistrationResult r = register_global(a, b, options);
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.status, GlobalRegistrationStatus::kNoConsensus);
  EXPECT_GT(r.num_matches, 200u);
  EXPECT_TRUE(r.T_target_source.matrix().isIdentity());
}

TEST(GlobalRegistration, TooSmallCloudsAreAStatus) {
  PointCloud tiny;
  for (int i = 0; i < 5; ++i) tiny.push_back({0.01f * i, 0.02f * (i % 2), 0});
  const GlobalRegistrationResult r = register_global(tiny, tiny);
  EXPECT_EQ(r.status, GlobalRegistrationStatus::kTooFewFeatures);
  EXPECT_STREQ(to_string(r.status), "too_few_features");
}

TEST(GlobalRegistration, BadInputThrows) {
  PointCloud empty, one;
  one.push_back({0, 0, 0});
  EXPECT_THROW(register_global(empty, one), Error);
  EXPECT_THROW(register_global(one, one), Error);  // one point has no spacing to derive a scale from
  GlobalRegistrationOptions options;
  options.voxel_m = -0.01f;  // 0 is kAutoVoxel
  EXPECT_THROW(register_global(one, one, options), Error);
  options = {};
  options.inlier_threshold_m = -1;
  EXPECT_THROW(register_global(one, one, options), Error);
  options = {};
  options.voxel_m = 0.01f;
  options.source_viewpoint = Eigen::Vector3f::Zero();  // the target's orientation rule left unsaid
  EXPECT_THROW(register_global(one, one, options), Error);
  FeatureCloud broken;
  broken.cloud = one;  // descriptors missing
  EXPECT_THROW(register_global(broken, broken), Error);
}

}  // namespace
}  // namespace recal
