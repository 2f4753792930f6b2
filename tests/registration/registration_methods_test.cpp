// Known-transform recovery for every method on simulated work cells: forward and inverse, from perturbed starts,
// with 1 and 2 threads (bitwise identical).
#include <gtest/gtest.h>

#include <cstring>

#include "recal/core/error.hpp"
#include "recal/registration/registration.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

using testing::bench_camera;
using testing::pinhole_camera;
using testing::random_motion;
using testing::render;
using testing::work_cell_scene;

struct Tolerance {
  double translation_m;
  double rotation_deg;
};

RegistrationSettings settings_for(RegistrationMethod method) {
  RegistrationSettings s;
  s.method = method;
  s.max_correspondence_distance_m = 0.1;
  s.criteria.max_iterations = 60;
  s.ndt.resolution_m = 0.2;
  if (method == RegistrationMethod::kIcp) {
    // Point-to-point needs the non-overlapping border trimmed away, and converges linearly.
    s.rejection.trimmed_keep_fraction = 0.9;
    s.criteria.max_iterations = 200;
  }
  return s;
}

// The ideal result differs from the truth by the sampling of the two views; these bound it per method.
Tolerance tolerance_for(RegistrationMethod method) {
  switch (method) {
    case RegistrationMethod::kIcp: return {2e-3, 0.2};
    case RegistrationMethod::kNdt: return {2e-3, 0.2};
    default: return {1e-3, 0.1};
  }
}

class MethodTest : public ::testing::TestWithParam<RegistrationMethod> {
 protected:
  static void SetUpTestSuite() {
    const auto scene = work_cell_scene();
    const Intrinsics K = pinhole_camera(4);
    T_world_target_ = bench_camera();
    truth_ = make_pose_rpy(deg_to_rad(2.0), deg_to_rad(-1.5), deg_to_rad(3.0), Eigen::Vector3d(0.03, -0.02, 0.015));
    target_ = new PointCloud(drop_invalid(render(scene, K, T_world_target_, 0.0, 1)));
    source_ = new PointCloud(drop_invalid(render(scene, K, T_world_target_ * truth_, 0.0, 2)));
  }
  static void TearDownTestSuite() {
    delete target_;
    delete source_;
  }
  static Eigen::Isometry3d T_world_target_, truth_;  // truth_ = T_target_source
  static PointCloud* target_;
  static PointCloud* source_;
};

Eigen::Isometry3d MethodTest::T_world_target_;
Eigen::Isometry3d MethodTest::truth_;
PointCloud* MethodTest::target_ = nullptr;
PointCloud* MethodTest::source_ = nullptr;

void expect_near(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const Tolerance& tolerance,
                 const std::string& what) {
  EXPECT_LT(translation_distance_m(estimate, truth), tolerance.translation_m) << what;
  EXPECT_LT(rad_to_deg(rotation_distance_rad(estimate, truth)), tolerance.rotation_deg) << what;
}

TEST_P(MethodTest, RecoversTheMotionForward) {
  const RegistrationResult result = register_clouds(*source_, *target_, settings_for(GetParam()));
  EXPECT_EQ(result.status, RegistrationStatus::kConverged) << to_string(result.status) << " "
                                                           << to_string(result.criterion);
  expect_near(result.T_target_source, truth_, tolerance_for(GetParam()), "forward");
  EXPECT_GT(result.fitness, 0.8);
  EXPECT_EQ(result.degeneracy.degenerate_dofs, 0);
}

TEST_P(MethodTest, RecoversTheMotionInverse) {
  const RegistrationResult result = register_clouds(*target_, *source_, settings_for(GetParam()));
  EXPECT_EQ(result.status, RegistrationStatus::kConverged) << to_string(result.status);
  expect_near(result.T_target_source, truth_.inverse(), tolerance_for(GetParam()), "inverse");
}

TEST_P(MethodTest, ConvergesFromPerturbedStarts) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Eigen::Isometry3d start = truth_ * random_motion(0.02, 2.0, seed);
    const RegistrationResult result = register_clouds(*source_, *target_, settings_for(GetParam()), start);
    EXPECT_EQ(result.status, RegistrationStatus::kConverged) << "seed " << seed;
    expect_near(result.T_target_source, truth_, tolerance_for(GetParam()), "seed " + std::to_string(seed));
  }
}

TEST_P(MethodTest, TwoThreadsGiveBitwiseTheSameResult) {
  RegistrationSettings one = settings_for(GetParam()), two = one;
  two.num_threads = 2;
  two.min_points_per_thread = 1;  // two threads however small the cloud
  const RegistrationResult a = register_clouds(*source_, *target_, one);
  const RegistrationResult b = register_clouds(*source_, *target_, two);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(0, std::memcmp(a.T_target_source.data(), b.T_target_source.data(), sizeof(double) * 16));
  EXPECT_EQ(0, std::memcmp(a.hessian.data(), b.hessian.data(), sizeof(double) * 36));
  EXPECT_EQ(a.mse_m2, b.mse_m2);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, MethodTest,
                         ::testing::Values(RegistrationMethod::kIcp, RegistrationMethod::kNicp,
                                           RegistrationMethod::kGicp, RegistrationMethod::kNdt,
                                           RegistrationMethod::kSymmetric),
                         [](const auto& test_info) { return to_string(test_info.param); });

}  // namespace
}  // namespace recal

namespace recal {
namespace {

TEST(CoarseToFine, VoxelLevelsOnCloudsWithoutNormals) {
  const Intrinsics K = testing::pinhole_camera(2);
  const Eigen::Isometry3d truth =
      make_pose_rpy(deg_to_rad(1.0), deg_to_rad(2.0), deg_to_rad(-3.0), Eigen::Vector3d(0.04, 0.02, -0.02));
  PointCloud target = drop_invalid(testing::render(testing::work_cell_scene(), K, testing::bench_camera(), 0.001, 1));
  PointCloud source =
      drop_invalid(testing::render(testing::work_cell_scene(), K, testing::bench_camera() * truth, 0.001, 2));
  target.normals.clear();
  source.normals.clear();
  RegistrationSettings s;
  s.method = RegistrationMethod::kSymmetric;
  auto level = [](double voxel_m, double max_distance_m) {
    ScheduleLevel l;
    l.voxel_m = voxel_m;
    l.max_correspondence_distance_m = max_distance_m;
    return l;
  };
  s.schedule = {level(0.04, 0.15), level(0.02, 0.05), level(0.01, 0.02)};
  s.keep_trace = true;
  const RegistrationResult r = register_clouds(source, target, s);
  EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(r.criterion);
  EXPECT_LT(translation_distance_m(r.T_target_source, truth), 2e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, truth)), 0.2);
  EXPECT_EQ(r.trace.back().level, 2);
  // The last level's clouds are the 1 cm voxel grids, smaller than the input.
  EXPECT_LT(r.num_source_points, source.size());

  s.estimate_missing_normals = false;
  EXPECT_THROW(register_clouds(source, target, s), Error);
}

}  // namespace
}  // namespace recal
