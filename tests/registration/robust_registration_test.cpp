// Robust kernels and rejectors in the loop: with outliers among the source points, they keep the pose where
// plain least squares is pulled away.
#include <gtest/gtest.h>

#include <random>

#include "recal/registration/registration.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

struct Corrupted {
  PointCloud source, target;
  Eigen::Isometry3d truth;
};

// The work cell seen twice; a third of the source points replaced by clutter hovering 1-4 cm above the surfaces
// (people's hands, cables: near enough to be paired).
const Corrupted& corrupted() {
  static const Corrupted c = [] {
    Corrupted out;
    const Intrinsics K = testing::pinhole_camera(4);
    out.truth = make_pose_rpy(deg_to_rad(1.0), 0.0, deg_to_rad(-1.0), Eigen::Vector3d(0.01, 0.01, -0.005));
    out.target = drop_invalid(testing::render(testing::work_cell_scene(), K, testing::bench_camera(), 0.0, 1));
    out.source = drop_invalid(
        testing::render(testing::work_cell_scene(), K, testing::bench_camera() * out.truth, 0.0, 2));
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> lift(0.01f, 0.04f);
    for (std::size_t i = 0; i < out.source.size(); i += 3) {
      out.source.points[i] -= lift(rng) * out.source.normals[i];  // normals face the camera: towards it
    }
    return out;
  }();
  return c;
}

double error_m(const RegistrationResult& r) { return translation_distance_m(r.T_target_source, corrupted().truth); }

RegistrationSettings base() {
  RegistrationSettings s;
  s.max_correspondence_distance_m = 0.08;
  s.criteria.max_iterations = 80;
  return s;
}

TEST(RobustRegistration, KernelsResistClutterThatPullsPlainLeastSquares) {
  const RegistrationResult plain = register_clouds(corrupted().source, corrupted().target, base());
  for (const std::string kernel : {"huber", "cauchy", "tukey", "geman_mcclure"}) {
    RegistrationSettings s = base();
    s.kernel = kernel;
    s.kernel_scale.adaptive = true;
    s.kernel_scale.mad_factor = 2.0;
    s.keep_trace = true;
    const RegistrationResult r = register_clouds(corrupted().source, corrupted().target, s);
    EXPECT_NE(r.status, RegistrationStatus::kDiverged) << kernel;
    EXPECT_LT(error_m(r), error_m(plain)) << kernel;
    ASSERT_FALSE(r.trace.empty());
    EXPECT_GT(r.trace.back().kernel_scale, 0.0) << kernel;
  }
  // The redescending kernels remove the clutter's pull almost entirely.
  RegistrationSettings tukey = base();
  tukey.kernel = "tukey";
  tukey.kernel_scale.adaptive = true;
  tukey.kernel_scale.mad_factor = 2.0;
  EXPECT_LT(error_m(register_clouds(corrupted().source, corrupted().target, tukey)), 2e-3);
  EXPECT_GT(error_m(plain), 2e-3);
}

TEST(RobustRegistration, AFixedKernelScaleWorksToo) {
  RegistrationSettings s = base();
  s.kernel = "cauchy";
  s.kernel_scale.value = 0.003;
  const RegistrationResult r = register_clouds(corrupted().source, corrupted().target, s);
  EXPECT_LT(error_m(r), error_m(register_clouds(corrupted().source, corrupted().target, base())));
}

TEST(RobustRegistration, RejectorsInTheLoop) {
  RegistrationSettings s = base();
  s.method = RegistrationMethod::kIcp;
  s.criteria.max_iterations = 150;
  s.rejection.median_factor = 2.0;
  s.rejection.median_min_distance_m = 0.002;
  s.rejection.one_to_one = true;
  const RegistrationResult r = register_clouds(corrupted().source, corrupted().target, s);
  EXPECT_NE(r.status, RegistrationStatus::kDiverged);
  EXPECT_LT(r.num_inliers, r.num_correspondences);  // the rejectors did remove pairs
  EXPECT_NEAR(r.fitness, static_cast<double>(r.num_inliers) / static_cast<double>(r.num_source_points), 1e-12);
  RegistrationSettings normals = base();
  normals.rejection.max_normal_angle_deg = 30;
  const RegistrationResult n = register_clouds(corrupted().source, corrupted().target, normals);
  EXPECT_EQ(n.status, RegistrationStatus::kConverged);
}

}  // namespace
}  // namespace recal
