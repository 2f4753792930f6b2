#include "recal/registration/patch_information.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/box_scenes.hpp"

namespace recal {
namespace {

using testing::bench_camera;
using testing::look_at;
using testing::pinhole_camera;
using testing::render;

constexpr double kNoiseM = 0.0015;  // Kinect v2 class axial noise at about a metre

DepthNoiseModel constant_noise(double sigma_m) {
  DepthNoiseModel noise;
  noise.a_mm = 1e3 * sigma_m;
  noise.b_mm_per_m = noise.c_mm_per_m2 = 0;
  return noise;
}

// Every `stride`-th current point posed by T and looked up in the reference image (pinhole): what the verdict's
// depth comparison hands over, consistent when within 1 cm of the reference surface.
std::vector<PosedSample> posed_samples(const PointCloud& current, const PointCloud& reference, const Intrinsics& K,
                                       const Eigen::Isometry3d& T_reference_current, int stride = 2) {
  std::vector<PosedSample> samples;
  for (std::size_t v = 0; v < current.height; v += static_cast<std::size_t>(stride)) {
    for (std::size_t u = 0; u < current.width; u += static_cast<std::size_t>(stride)) {
      const std::size_t i = v * current.width + u;
      if (!current.is_valid(i)) continue;
      const Eigen::Vector3f p = (T_reference_current * current.points[i].cast<double>()).cast<float>();
      if (p.z() <= 0.05f) continue;
      const int pu = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
      const int pv = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (pu < 0 || pv < 0 || pu >= K.width || pv >= K.height) continue;
      const std::size_t j = static_cast<std::size_t>(pv) * reference.width + static_cast<std::size_t>(pu);
      if (!reference.is_valid(j)) continue;
      PosedSample s;
      s.pixel = static_cast<std::uint32_t>(j);
      s.point = p;
      s.reference_point = reference.points[j];
      s.consistent = std::abs(reference.normals[j].dot(p - reference.points[j])) < 0.01f;
      samples.push_back(s);
    }
  }
  return samples;
}

struct Analysed {
  PatchAnalysis analysis;
  PoseUncertainty uncertainty;
};

Analysed analyse(const testing::Scene& reference_scene, const testing::Scene& current_scene,
                 const Eigen::Isometry3d& T_world_camera, unsigned seed, double noise_m = kNoiseM, int stride = 2) {
  const Intrinsics K = pinhole_camera();
  const PointCloud reference = render(reference_scene, K, T_world_camera, noise_m, 1);
  const PointCloud current = render(current_scene, K, T_world_camera, noise_m, seed);
  const ReferencePatches patches = fit_reference_patches(reference, constant_noise(noise_m));
  Analysed a;
  a.analysis = analyse_patches(patches, posed_samples(current, reference, K, Eigen::Isometry3d::Identity(), stride));
  a.uncertainty = pose_uncertainty(a.analysis.information, a.analysis.centroid, a.analysis.centroid.norm());
  return a;
}

TEST(PatchInformation, ABarePlaneLeavesItsSlidesAndSpinUnbounded) {
  // Straight down at a bench top that fills the view: only the normal translation and the two tilts are pinned.
  const Eigen::Isometry3d camera = look_at({0, 0, 0.8}, {0, 0, 0});
  const Analysed a = analyse(testing::plane_scene(), testing::plane_scene(), camera, 2);
  ASSERT_GT(a.analysis.agreeing_patches, 1000u);
  // Pixel counting gave each slide a sigma of hundredths of a millimetre; per patch, with the normals' noise
  // taken out, a slide is not bounded to within five times the default tolerance (1 mm).
  EXPECT_GT(a.uncertainty.translation_sigma_m, 0.005) << a.uncertainty.translation_sigma_m;
  EXPECT_GT(a.uncertainty.rotation_sigma_rad, deg_to_rad(1.0)) << a.uncertainty.rotation_sigma_rad;
  // The weakest translation lies in the plane.
  EXPECT_LT(std::abs(a.uncertainty.weakest_translation.z()), 0.1) << a.uncertainty.weakest_translation.transpose();
}

TEST(PatchInformation, AWorkCellIsPinnedToTenthsOfAMillimetreInEveryDirection) {
  const Analysed a = analyse(testing::work_cell_scene(), testing::work_cell_scene(), bench_camera(), 2);
  EXPECT_LT(a.uncertainty.translation_sigma_m, 0.0003) << a.uncertainty.translation_sigma_m;
  EXPECT_LT(rad_to_deg(a.uncertainty.rotation_sigma_rad), 0.02) << rad_to_deg(a.uncertainty.rotation_sigma_rad);
  EXPECT_LT(a.analysis.systematic_sigma_m, 0.0002);  // independent noise: nothing shared within a patch
}

// The reported covariance is what the estimate's scatter is: over noise seeds, the Gauss-Newton step from the true
// pose (the estimate's error) lies within the 95 % bound of the translation about as often as it should.
TEST(PatchInformation, TheCovariancePredictsTheEstimatesScatter) {
  int inside = 0, trials = 0;
  for (unsigned seed = 2; seed < 32; ++seed) {
    const Analysed a = analyse(testing::work_cell_scene(), testing::work_cell_scene(), bench_camera(), seed);
    const Vector6d xi = a.analysis.step(1.0);
    const Eigen::Vector3d at_point = xi.tail<3>() + xi.head<3>().cross(a.uncertainty.point);
    // 2.80 sigma of the largest axis: the radius holding 95 % of a 3-D Gaussian that were isotropic at that sigma.
    inside += at_point.norm() <= 2.80 * a.uncertainty.translation_sigma_m;
    ++trials;
  }
  EXPECT_GE(inside, trials * 85 / 100) << inside << " of " << trials;
}

TEST(PatchInformation, ErrorsAPatchsPixelsShareWidenTheBound) {
  // Offsets shared by each 8 x 8 block of pixels (what a time-of-flight camera's multipath does) are noise the
  // per-pixel spread does not show; the systematic part picks them up.
  const Intrinsics K = pinhole_camera();
  const testing::Scene scene = testing::work_cell_scene();
  const PointCloud reference = render(scene, K, bench_camera());
  PointCloud current = render(scene, K, bench_camera(), kNoiseM, 2);
  std::mt19937 rng(7);
  std::normal_distribution<float> offset(0.0f, 0.001f);
  std::vector<float> block_offset(64 * 53);
  for (float& o : block_offset) o = offset(rng);
  for (std::size_t i = 0; i < current.size(); ++i) {
    if (!current.is_valid(i)) continue;
    const std::size_t u = i % current.width, v = i / current.width;
    current.points[i] *= 1.0f + block_offset[(v / 8) * 64 + u / 8] / current.points[i].norm();
  }
  const ReferencePatches patches = fit_reference_patches(reference, constant_noise(kNoiseM));
  const PatchAnalysis shared = analyse_patches(patches, posed_samples(current, reference, K, Eigen::Isometry3d::Identity(), 1));
  EXPECT_NEAR(shared.systematic_sigma_m, 0.001, 0.0004);
}

TEST(PatchInformation, AMovedObjectTakesNoPartAndDoesNotPullTheStep) {
  testing::Scene moved = testing::work_cell_scene();
  moved.boxes[3].T_world_box.translation().x() += 0.01;  // a box pushed 1 cm along the bench
  const Analysed a = analyse(testing::work_cell_scene(), moved, bench_camera(), 2);
  const Analysed still = analyse(testing::work_cell_scene(), testing::work_cell_scene(), bench_camera(), 2);
  EXPECT_LT(a.analysis.agreeing_patches + 20, still.analysis.agreeing_patches);
  const Vector6d xi = a.analysis.step(1.0);
  EXPECT_LT(xi.tail<3>().norm(), 0.0003) << xi.transpose();
}

TEST(PatchInformation, UncertaintyOfAFreeDirectionIsReportedUnbounded) {
  Matrix6d H = Matrix6d::Identity() * 1e6;
  H(3, 3) = 0;  // nothing pins translation along x
  const PoseUncertainty u = pose_uncertainty(H, Eigen::Vector3d(0, 0, 1), 1.0);
  EXPECT_EQ(u.translation_sigma_m, PoseUncertainty::kUnbounded);
  EXPECT_GT(std::abs(u.weakest_translation.x()), 0.99);
  EXPECT_NEAR(rad_to_deg(u.rotation_sigma_rad), rad_to_deg(1e-3), 1e-6);
}

}  // namespace
}  // namespace recal
