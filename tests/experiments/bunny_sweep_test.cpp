// The sweep's definition against the study's Table 2 and parameters, and the methods it runs.
#include "recal/lab/bunny_sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/study_parameters.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

TEST(BunnySweep, TestsAreTheStudysTable2) {
  const std::vector<SweepTest> tests = bunny_sweep_tests();
  ASSERT_EQ(tests.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(tests[static_cast<std::size_t>(i)].number, i + 1);
  EXPECT_EQ(tests[0].direction, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(tests[1].direction, Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(tests[2].direction, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(tests[3].translation_m, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(tests[4].translation_m, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(tests[5].translation_m, Eigen::Vector3d(0.5, 0.5, 0));
  EXPECT_EQ(tests[6].translation_m, Eigen::Vector3d(0.5, 0.5, 0.5));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(tests[static_cast<std::size_t>(i)].kind, SweepKind::kTranslation);
  for (int i = 3; i < 7; ++i) EXPECT_EQ(tests[static_cast<std::size_t>(i)].kind, SweepKind::kRotation);

  const std::vector<double> t = bunny_sweep_values(SweepKind::kTranslation, false);
  ASSERT_EQ(t.size(), 81u);
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_DOUBLE_EQ(t.back(), 4);
  const std::vector<double> r = bunny_sweep_values(SweepKind::kRotation, false);
  ASSERT_EQ(r.size(), 91u);
  EXPECT_DOUBLE_EQ(r.back(), 90);
  for (SweepKind kind : {SweepKind::kTranslation, SweepKind::kRotation}) {
    const std::vector<double> quick = bunny_sweep_values(kind, true);
    EXPECT_EQ(quick.size(), 5u);
    EXPECT_DOUBLE_EQ(quick.front(), 0);
    EXPECT_DOUBLE_EQ(quick.back(), kind == SweepKind::kTranslation ? 4 : 90);
  }
  EXPECT_EQ(bunny_sweep_rotation_axes().front(), Eigen::Vector3d::UnitZ());
}

TEST(BunnySweep, MotionsRotateAboutTheOriginThenTranslate) {
  const std::vector<SweepTest> tests = bunny_sweep_tests();
  const Eigen::Isometry3d t3 = bunny_sweep_motion(tests[2], 2.0, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(t3.translation().isApprox(Eigen::Vector3d(2, 2, 2)));
  EXPECT_NEAR(rotation_angle_rad(t3), 0, 1e-15);
  const Eigen::Isometry3d t6 = bunny_sweep_motion(tests[5], 30, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(t6.translation().isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  EXPECT_NEAR(rad_to_deg(rotation_angle_rad(t6)), 30, 1e-12);
  // p' = R p + t: the x axis turns towards y.
  EXPECT_TRUE((t6 * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0.5 + std::cos(kPi / 6), 0.5 + 0.5, 0)));
  const Eigen::Isometry3d about_y = bunny_sweep_motion(tests[3], 90, Eigen::Vector3d::UnitY());
  EXPECT_TRUE((about_y * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 0, -1)));
}

TEST(StudyParameters, PhaseOneMapsPclsCriteria) {
  for (RegistrationMethod m : {RegistrationMethod::kIcp, RegistrationMethod::kNicp, RegistrationMethod::kGicp,
                               RegistrationMethod::kNdt}) {
    const RegistrationSettings s = study_bunny_settings(m);
    EXPECT_EQ(s.method, m);
    EXPECT_NO_THROW(s.validate());
    EXPECT_EQ(s.criteria.max_iterations, 1000);
    ASSERT_TRUE(s.criteria.translation_epsilon_m.has_value());
    EXPECT_NEAR(*s.criteria.translation_epsilon_m, 3.1623e-4, 1e-8);  // sqrt(1e-7 m^2)
    EXPECT_DOUBLE_EQ(s.criteria.rotation_epsilon_deg.value(), 0.5);
    EXPECT_FALSE(s.criteria.absolute_mse_m2 || s.criteria.relative_mse || s.criteria.max_similar_iterations ||
                 s.criteria.max_translation_from_initial_m || s.criteria.max_rotation_from_initial_deg);
    EXPECT_TRUE(std::isinf(s.max_correspondence_distance_m));  // no rejection
    EXPECT_FALSE(s.rejection.max_distance_m || s.rejection.median_factor || s.rejection.trimmed_keep_fraction ||
                 s.rejection.max_normal_angle_deg || s.rejection.one_to_one || s.mutual);
    EXPECT_TRUE(s.kernel.empty());
  }
  // NDT: coarse to fine, ending on 3 cm cells.
  const RegistrationSettings ndt = study_bunny_settings(RegistrationMethod::kNdt);
  ASSERT_EQ(ndt.schedule.size(), 3u);
  EXPECT_DOUBLE_EQ(ndt.schedule.back().ndt_resolution_m.value(), 0.03);
  EXPECT_TRUE(study_bunny_settings(RegistrationMethod::kIcp).schedule.empty());
  const RegistrationSettings work = study_workcell_settings(RegistrationMethod::kIcp);
  EXPECT_DOUBLE_EQ(work.max_correspondence_distance_m, 0.5);
  EXPECT_DOUBLE_EQ(work.criteria.rotation_epsilon_deg.value(), 0.1);
  EXPECT_EQ(work.criteria.max_iterations, 100);
  const RegistrationSettings keys = study_keypoint_settings(RegistrationMethod::kIcp);
  EXPECT_NEAR(keys.criteria.translation_epsilon_m.value(), 1e-4, 1e-12);
}

TEST(Methods, PoseErrorAndCorrectness) {
  const Eigen::Isometry3d truth = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(90), Eigen::Vector3d(1, 0, 0));
  const Eigen::Isometry3d estimate = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(88), Eigen::Vector3d(1, 0.003, 0));
  PointCloud cloud;
  cloud.push_back(Eigen::Vector3f(0, 0, 0));
  cloud.push_back(Eigen::Vector3f(1, 0, 0));
  const PoseError e = pose_error(estimate, truth, &cloud);
  EXPECT_NEAR(e.translation_m, 0.003, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 2, 1e-9);
  // The point 1 m from the axis moves by 2 sin(1 deg) beside the 3 mm offset.
  EXPECT_NEAR(e.max_displacement_m, (estimate * Eigen::Vector3d(1, 0, 0) - truth * Eigen::Vector3d(1, 0, 0)).norm(),
              1e-12);
  EXPECT_GT(e.max_displacement_m, 0.03);
  EXPECT_FALSE(is_correct(e, {0.01, 1.0}));
  EXPECT_TRUE(is_correct(e, {0.01, 2.5}));
  EXPECT_FALSE(is_correct(e, {0.001, 2.5}));
  EXPECT_EQ(pose_error(estimate, truth).max_displacement_m, 0);
}

TEST(Methods, MseIsEquation32WithNearestNeighbours) {
  PointCloud target;
  for (float x : {0.0f, 1.0f, 2.0f}) target.push_back(Eigen::Vector3f(x, 0, 0));
  PointCloud source;
  source.push_back(Eigen::Vector3f(0, 0.1f, 0));    // 0.1 m from (0, 0, 0)
  source.push_back(Eigen::Vector3f(1.2f, 0, 0));    // 0.2 m from (1, 0, 0)
  source.push_back(Eigen::Vector3f(50, 0, 0));      // far: no gate, 48 m from (2, 0, 0)
  const double expected = (0.01 + 0.04 + 48.0 * 48.0) / 3;
  EXPECT_NEAR(nearest_neighbour_mse_m2(source, target, Eigen::Isometry3d::Identity()), expected, 1e-5);
  // Moving the source moves the pairs.
  const Eigen::Isometry3d shift = make_pose(Eigen::Vector3d::UnitZ(), 0, Eigen::Vector3d(0, -0.1, 0));
  EXPECT_NEAR(nearest_neighbour_mse_m2(source, target, shift), (0 + 0.04 + 0.01 + 48.0 * 48.0 + 0.01) / 3, 1e-5);
  EXPECT_EQ(nearest_neighbour_mse_m2(PointCloud{}, target, Eigen::Isometry3d::Identity()), 0);
  EXPECT_THROW(nearest_neighbour_mse_m2(source, PointCloud{}, Eigen::Isometry3d::Identity()), Error);
}

// recal's global+fine needs no initial guess: the bunny 3 m and 60 degrees away is found, where ICP is lost.
TEST(Methods, GlobalFineRecoversAMotionIcpCannot) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const std::vector<MethodSpec> methods = bunny_sweep_methods();
  ASSERT_EQ(methods.size(), 5u);
  EXPECT_EQ(methods.front().name, "icp");
  EXPECT_EQ(methods.back().name, "global+fine");
  ASSERT_TRUE(methods.back().global.has_value());

  PointCloud bunny = read_point_cloud(file);
  NormalOptions normal_options;
  normal_options.viewpoint = Eigen::Vector3f(0, 0, 1);
  estimate_normals(bunny, normal_options);
  const Eigen::Isometry3d T = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(60), Eigen::Vector3d(3, 0, 0));
  const PointCloud target = transformed(bunny, T);
  const Viewpoints views{Eigen::Vector3f(0, 0, 1), (T * Eigen::Vector3d(0, 0, 1)).cast<float>()};

  const MethodOutcome global = run_method(methods.back(), bunny, target, Eigen::Isometry3d::Identity(), views);
  ASSERT_TRUE(global.global_status.has_value());
  EXPECT_EQ(*global.global_status, GlobalRegistrationStatus::kSuccess);
  const PoseError ge = pose_error(global.T_target_source, T, &bunny);
  EXPECT_TRUE(is_correct(ge, bunny_correctness())) << ge.translation_m << " m, " << ge.rotation_deg << " deg";
  EXPECT_LT(global.mse_m2, 1e-10);
  EXPECT_GT(global.time_ms, 0);

  const MethodOutcome icp = run_method(methods.front(), bunny, target, Eigen::Isometry3d::Identity(), views);
  EXPECT_FALSE(icp.global_status.has_value());
  EXPECT_FALSE(is_correct(pose_error(icp.T_target_source, T, &bunny), bunny_correctness()));
}

}  // namespace
}  // namespace recal::experiments
