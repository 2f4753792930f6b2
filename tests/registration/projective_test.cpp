// The projective fast path: association against brute-force projection, and registration of organized frame pairs
// (with and without a pyramid schedule).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "recal/core/error.hpp"
#include "recal/registration/engine/projective_associator.hpp"
#include "recal/registration/registration.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

using testing::bench_camera;
using testing::pinhole_camera;
using testing::render;
using testing::work_cell_scene;

struct FramePair {
  PointCloud source, target;
  Eigen::Isometry3d truth;  // T_target_source
  Intrinsics K;
};

// Rendered through an ideal pinhole, or (distorted) through the Kinect v2's lens model as a real frame pair is.
FramePair frame_pair(int step, double noise_m = 0.0, bool distorted = false) {
  FramePair f;
  f.K = pinhole_camera(step);
  if (distorted) f.K.distortion = Intrinsics::kinect_v2().distortion;
  f.truth = make_pose_rpy(deg_to_rad(1.0), deg_to_rad(-0.8), deg_to_rad(1.5), Eigen::Vector3d(0.015, -0.01, 0.01));
  f.target = render(work_cell_scene(), f.K, bench_camera(), noise_m, 1);
  f.source = render(work_cell_scene(), f.K, bench_camera() * f.truth, noise_m, 2);
  return f;
}

// Every source point against brute force in double precision: transform to the target camera, project (through
// the lens model when there is one), round. The association computes in float, so a projection within 1e-3 px of
// a pixel border may round either way; everywhere else the pixel must be exactly the one projected to.
void expect_pairs_at_projected_pixels(const FramePair& f) {
  ProblemAttributes a;
  a.target_grid = true;
  const RegistrationProblem problem(f.source, f.target, a);
  ProjectiveAssociationOptions options;
  options.intrinsics = f.K;
  options.max_distance_m = 1.0;
  const ProjectiveAssociator associator(problem, options);
  const Eigen::Isometry3d T = problem.to_centred(f.truth);
  Correspondences pairs;
  associator.associate(T, 1, pairs);
  const auto near_border = [](double x) { return std::abs(x - std::floor(x) - 0.5) < 1e-3; };
  std::size_t checked = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d p = f.truth * f.source.points[problem.source().source_index[i]].cast<double>();
    const Eigen::Vector2d uv = f.K.project(p);
    if (near_border(uv.x()) || near_border(uv.y())) continue;
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (!f.K.contains(uv.x(), uv.y()) || !f.target.is_valid(f.target.width * v + u)) {
      EXPECT_EQ(pairs.target[i], kNoMatch);
      continue;
    }
    ASSERT_NE(pairs.target[i], kNoMatch);
    EXPECT_EQ(pairs.target[i], static_cast<std::uint32_t>(f.target.width * v + u));
    const double d = (p - f.target.points[pairs.target[i]].cast<double>()).squaredNorm();
    EXPECT_NEAR(pairs.distance_sq[i], d, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, pairs.size() / 2);
}

TEST(ProjectiveAssociator, PairsEachPointWithThePixelItProjectsTo) {
  expect_pairs_at_projected_pixels(frame_pair(8));
}

// The same through the Kinect v2's Brown-Conrady model, at full resolution: 217k points, so the kernel's chunks,
// their tails and the lens polynomial all take part.
TEST(ProjectiveAssociator, PairsEachPointWithThePixelItProjectsToThroughTheLens) {
  expect_pairs_at_projected_pixels(frame_pair(1, 0.0, true));
}

TEST(ProjectiveAssociator, AWindowFindsTheClosestPixel) {
  const FramePair f = frame_pair(8);
  ProblemAttributes a;
  a.target_grid = true;
  const RegistrationProblem problem(f.source, f.target, a);
  ProjectiveAssociationOptions options;
  options.intrinsics = f.K;
  options.max_distance_m = 1.0;
  Correspondences single, window;
  ProjectiveAssociator(problem, options).associate(problem.to_centred(f.truth), 1, single);
  options.window_radius_px = 2;
  ProjectiveAssociator(problem, options).associate(problem.to_centred(f.truth), 1, window);
  for (std::size_t i = 0; i < single.size(); ++i) {
    if (single.matched(i)) {
      // The window includes the projected pixel. The two code paths round differently (float positions ~1 m with
      // ~1e-7 m rounding), hence the small absolute slack [m^2].
      EXPECT_LE(window.distance_sq[i], single.distance_sq[i] + 1e-8f);
    }
  }
}

TEST(ProjectiveAssociator, RefusesAnUnorganizedTargetOrAMismatchedGrid) {
  const FramePair f = frame_pair(8);
  ProblemAttributes a;
  const RegistrationProblem compact(f.source, f.target, a);
  ProjectiveAssociationOptions options;
  options.intrinsics = f.K;
  EXPECT_THROW(ProjectiveAssociator(compact, options), Error);
  a.target_grid = true;
  const RegistrationProblem grid(f.source, f.target, a);
  options.intrinsics = pinhole_camera(4);
  EXPECT_THROW(ProjectiveAssociator(grid, options), Error);
}

RegistrationSettings projective_settings(const Intrinsics& K, RegistrationMethod method) {
  RegistrationSettings s;
  s.method = method;
  s.association = AssociationKind::kProjective;
  s.target_intrinsics = K;
  s.max_correspondence_distance_m = 0.1;
  s.criteria.max_iterations = 40;
  return s;
}

TEST(ProjectiveRegistration, RecoversTheMotionOfAFramePair) {
  const FramePair f = frame_pair(2, 0.001);
  // Projective pairs lie off along the surface, so only the models that let surfaces slide suit them (point-to-point
  // ICP creeps; see docs/REGISTRATION.md).
  for (RegistrationMethod method :
       {RegistrationMethod::kNicp, RegistrationMethod::kGicp, RegistrationMethod::kSymmetric}) {
    const RegistrationResult r = register_clouds(f.source, f.target, projective_settings(f.K, method));
    EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(method);
    EXPECT_LT(translation_distance_m(r.T_target_source, f.truth), 1e-3) << to_string(method);
    EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, f.truth)), 0.15) << to_string(method);
  }
}

TEST(ProjectiveRegistration, TwoThreadsGiveBitwiseTheSameResult) {
  const FramePair f = frame_pair(2, 0.001);
  RegistrationSettings one = projective_settings(f.K, RegistrationMethod::kNicp), two = one;
  two.num_threads = 2;
  one.min_points_per_thread = two.min_points_per_thread = 1;  // two threads even on small levels
  one.kernel = two.kernel = "cauchy";  // the weighted kernel path too
  one.kernel_scale.adaptive = two.kernel_scale.adaptive = true;
  const RegistrationResult a = register_clouds(f.source, f.target, one);
  const RegistrationResult b = register_clouds(f.source, f.target, two);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(0, std::memcmp(a.T_target_source.data(), b.T_target_source.data(), sizeof(double) * 16));
  EXPECT_EQ(0, std::memcmp(a.hessian.data(), b.hessian.data(), sizeof(double) * 36));
}

TEST(ProjectiveRegistration, APyramidScheduleConvergesToTheSamePose) {
  const FramePair f = frame_pair(1, 0.001);
  RegistrationSettings s = projective_settings(f.K, RegistrationMethod::kNicp);
  auto level = [](int pyramid, double max_distance_m) {
    ScheduleLevel l;
    l.pyramid_level = pyramid;
    l.max_correspondence_distance_m = max_distance_m;
    l.max_iterations = 10;
    return l;
  };
  s.schedule = {level(2, 0.1), level(1, 0.05), level(0, 0.02)};
  s.keep_trace = true;
  const RegistrationResult r = register_clouds(f.source, f.target, s);
  EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(r.criterion);
  EXPECT_LT(translation_distance_m(r.T_target_source, f.truth), 1e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, f.truth)), 0.05);
  ASSERT_FALSE(r.trace.empty());
  EXPECT_EQ(r.trace.front().level, 0);
  EXPECT_EQ(r.trace.back().level, 2);
  EXPECT_EQ(static_cast<int>(r.trace.size()), r.iterations);
}

// Thinning only the source keeps every level's target at full resolution: fewer points, the same surface.
TEST(ProjectiveRegistration, ASourceOnlyPyramidUsesFewerPointsAndConverges) {
  const FramePair f = frame_pair(1, 0.001);
  RegistrationSettings s = projective_settings(f.K, RegistrationMethod::kNicp);
  ScheduleLevel thin;
  thin.source_pyramid_level = 2;
  s.schedule = {thin};
  const RegistrationResult r = register_clouds(f.source, f.target, s);
  EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(r.criterion);
  EXPECT_LT(translation_distance_m(r.T_target_source, f.truth), 1e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, f.truth)), 0.05);
  const RegistrationResult full =
      register_clouds(f.source, f.target, projective_settings(f.K, RegistrationMethod::kNicp));
  EXPECT_LT(r.num_correspondences, full.num_correspondences / 10);  // a sixteenth of the pixels, give or take
  EXPECT_GT(r.num_correspondences, full.num_correspondences / 25);
}

// A target prepared once gives bit for bit the results of registering against the cloud itself, whatever the
// gates and iterations of each call, and for its first levels alone; other methods or schedules are refused.
TEST(PreparedTarget, GivesTheSameResultsAndRefusesOtherSchedules) {
  const FramePair f = frame_pair(2, 0.001);
  RegistrationSettings s = projective_settings(f.K, RegistrationMethod::kNicp);
  ScheduleLevel coarse, fine;
  coarse.pyramid_level = 1;
  coarse.max_correspondence_distance_m = 0.1;
  fine.source_pyramid_level = 1;
  s.schedule = {coarse, fine};
  const PreparedTarget prepared(f.target, s);
  for (double gate : {0.1, 0.03}) {
    RegistrationSettings call = s;
    call.max_correspondence_distance_m = gate;
    call.criteria.max_iterations = 12;
    const RegistrationResult direct = register_clouds(f.source, f.target, call);
    const RegistrationResult reused = register_clouds(f.source, prepared, call);
    EXPECT_EQ(direct.iterations, reused.iterations);
    EXPECT_EQ(0, std::memcmp(direct.T_target_source.data(), reused.T_target_source.data(), sizeof(double) * 16));
  }
  RegistrationSettings first_level = s;
  first_level.schedule.pop_back();
  ASSERT_TRUE(prepared.fits(first_level));
  const RegistrationResult look = register_clouds(f.source, prepared, first_level);
  EXPECT_EQ(0, std::memcmp(register_clouds(f.source, f.target, first_level).T_target_source.data(),
                           look.T_target_source.data(), sizeof(double) * 16));
  RegistrationSettings other_schedule = s;
  other_schedule.schedule[1].pyramid_level = 1;
  EXPECT_FALSE(prepared.fits(other_schedule));
  EXPECT_THROW(register_clouds(f.source, prepared, other_schedule), Error);
  RegistrationSettings other_method = s;
  other_method.method = RegistrationMethod::kGicp;
  EXPECT_FALSE(prepared.fits(other_method));
}

TEST(ProjectiveRegistration, SubsampledIntrinsicsProjectOntoTheSubsampledGrid) {
  const Intrinsics K = pinhole_camera(1);
  const Intrinsics K4 = subsample_intrinsics(K, 4);
  const Eigen::Vector3d p(0.1, -0.2, 1.3);
  const Eigen::Vector2d full = K.project_pinhole(p), coarse = K4.project_pinhole(p);
  EXPECT_NEAR(coarse.x() * 4, full.x(), 1e-9);
  EXPECT_NEAR(coarse.y() * 4, full.y(), 1e-9);
  const PointCloud cloud = render(work_cell_scene(), K, bench_camera());
  const PointCloud sub = subsample_grid(cloud, 4);
  EXPECT_EQ(sub.width, static_cast<std::size_t>(K4.width));
  EXPECT_EQ(sub.height, static_cast<std::size_t>(K4.height));
  EXPECT_EQ(sub.points[sub.width * 3 + 5], cloud.points[cloud.width * 12 + 20]);
  // A coarse-to-fine run subsamples its source levels from the finest one: the same pixels (each element's
  // intensity is the index of the pixel it came from; positions hold NaN where the render has no surface).
  PointCloud indexed = cloud;
  indexed.intensities.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) indexed.intensities[i] = static_cast<float>(i);
  const PointCloud direct = subsample_grid(indexed, 8), twice = subsample_grid(subsample_grid(indexed, 2), 4);
  EXPECT_EQ(twice.width, direct.width);
  EXPECT_EQ(twice.height, direct.height);
  EXPECT_EQ(twice.intensities, direct.intensities);
  EXPECT_EQ(twice.valid, direct.valid);
}

}  // namespace
}  // namespace recal
