// The measured depth and IR noise of the simulator against the sensor model's formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "recal/sim/renderer.hpp"
#include "sim_test_scenes.hpp"

namespace recal::sim {
namespace {

using testing::plane;
using testing::scene_of;

const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

struct NoiseStats {
  double sigma = 0.0;       // std of (measured - true) [m]
  double mean = 0.0;        // mean of (measured - true) [m]
  double normalised = 0.0;  // std of (measured - true) / sigma_model
  double quantised_sigma = 0.0;
  std::size_t count = 0;
};

// Depth error statistics over the pixels in [u0, u1) x [v0, v1) of a plane render.
NoiseStats measure(const Renderer& renderer, const SceneSnapshot& scene, const Eigen::Vector3d& normal, int u0,
                   int u1, int v0, int v1) {
  RenderOptions options;
  options.float_depth = true;
  options.true_depth = true;
  options.seed = 11;
  const RenderResult r = renderer.render(scene, kIdentity, options);
  double sum = 0, sum_sq = 0, sum_norm_sq = 0, sum_q_sq = 0;
  NoiseStats s;
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) {
      const float measured = r.depth_m.at(u, v), truth = r.true_depth_m.at(u, v);
      if (std::isnan(measured) || std::isnan(truth)) continue;
      const Eigen::Vector3d d = renderer.rays().ray(u, v).cast<double>();
      const double theta = std::acos(std::abs(normal.normalized().dot(d)) / d.norm());
      const double model = SensorModel::axial_sigma_m(truth, theta) * renderer.sensor().noise_scale;
      const double e = static_cast<double>(measured) - truth;
      const double q = r.frame.depth.at(u, v) * renderer.sensor().depth_step_m - truth;
      sum += e;
      sum_sq += e * e;
      sum_norm_sq += (e / model) * (e / model);
      sum_q_sq += q * q;
      ++s.count;
    }
  }
  const double n = static_cast<double>(s.count);
  s.mean = sum / n;
  s.sigma = std::sqrt(sum_sq / n - s.mean * s.mean);
  s.normalised = std::sqrt(sum_norm_sq / n);
  s.quantised_sigma = std::sqrt(sum_q_sq / n);
  return s;
}

TEST(NoiseModel, AxialSigmaAtOnePointFiveMetresMatchesFankhauser) {
  // sigma_z(1.5 m, 0) = 1.5 - 0.75 + 0.675 = 1.425 mm.
  EXPECT_NEAR(SensorModel::axial_sigma_m(1.5, 0.0), 1.425e-3, 1e-9);
  const Renderer renderer;  // full Kinect v2 model
  const Eigen::Vector3d normal(0, 0, -1);
  // The centre of the image looks at the plane head on (theta < 8 degrees there).
  const NoiseStats s = measure(renderer, scene_of({plane({0, 0, 1.5}, normal, 0.8)}), normal, 206, 306, 154, 254);
  ASSERT_GT(s.count, 9000u);
  EXPECT_NEAR(s.sigma, 1.425e-3, 0.1 * 1.425e-3);
  EXPECT_NEAR(s.mean, 0.0, 5e-5);
  // Rounding to 1 mm adds its uniform variance (1/12 mm^2) and nothing else.
  EXPECT_NEAR(s.quantised_sigma, std::sqrt(1.425e-3 * 1.425e-3 + 1e-6 / 12), 0.1 * 1.45e-3);
}

TEST(NoiseModel, NoiseGrowsWithIncidenceAsTheModelSays) {
  const Renderer renderer;
  // A plane tilted 60 degrees: theta varies across the image from ~35 to ~85 degrees.
  const Eigen::Vector3d normal = Eigen::Vector3d(std::sin(1.05), 0.0, -std::cos(1.05));
  const NoiseStats s = measure(renderer, scene_of({plane({0, 0, 1.5}, normal, 0.9)}), normal, 0, 512, 0, 424);
  ASSERT_GT(s.count, 50000u);
  EXPECT_NEAR(s.normalised, 1.0, 0.1);
  EXPECT_GT(s.sigma, 1.6e-3);  // clearly above the head-on value
}

TEST(NoiseModel, ExtraNoiseScaleMultipliesSigma) {
  SensorModel sensor;
  sensor.noise_scale = 3.0;
  const Renderer renderer(Intrinsics::kinect_v2(), sensor);
  const Eigen::Vector3d normal(0, 0, -1);
  const NoiseStats s = measure(renderer, scene_of({plane({0, 0, 1.5}, normal, 0.8)}), normal, 206, 306, 154, 254);
  EXPECT_NEAR(s.sigma, 3 * 1.425e-3, 0.1 * 3 * 1.425e-3);
}

TEST(NoiseModel, WeakReturnsAreNoisier) {
  SensorModel sensor;
  const Renderer renderer(Intrinsics::kinect_v2(), sensor);
  const Eigen::Vector3d normal(0, 0, -1);
  // Albedo 0.02 at 1.5 m: amplitude ~ 10000 * 0.02 / 2.25 = 89 DN < the 150 DN reference -> sigma * sqrt(150/89).
  const NoiseStats s = measure(renderer, scene_of({plane({0, 0, 1.5}, normal, 0.02)}), normal, 236, 276, 184, 224);
  const double amplitude = sensor.ir_gain * 0.02 / (1.5 * 1.5);
  EXPECT_NEAR(s.sigma, 1.425e-3 * std::sqrt(sensor.noise_reference_amplitude / amplitude), 0.12 * 1.425e-3 * 1.3);
}

TEST(NoiseModel, IrShotNoiseMatchesTheModel) {
  const SensorModel sensor;
  const Renderer renderer(Intrinsics::kinect_v2(), sensor);
  RenderOptions options;
  options.seed = 5;
  const RenderResult r = renderer.render(scene_of({plane({0, 0, 1.5}, {0, 0, -1}, 0.5)}), kIdentity, options);
  // Near the centre the expected amplitude is nearly constant; compare the spread with sqrt(gain a + read^2).
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (int v = 194; v < 214; ++v) {
    for (int u = 246; u < 266; ++u) {
      const double x = r.frame.ir->at(u, v);
      sum += x;
      sum_sq += x * x;
      ++n;
    }
  }
  const double mean = sum / n, sigma = std::sqrt(sum_sq / n - mean * mean);
  const double expected_mean = sensor.ir_gain * 0.5 / (1.5 * 1.5);
  EXPECT_NEAR(mean, expected_mean, 0.01 * expected_mean);
  const double expected_sigma = std::sqrt(sensor.ir_shot_noise_gain * expected_mean + sensor.ir_read_noise * sensor.ir_read_noise);
  EXPECT_NEAR(sigma, expected_sigma, 0.12 * expected_sigma);
}

TEST(NoiseModel, LateralNoiseMovesDepthEdges) {
  // A step edge: with lateral noise the column where the near surface ends varies from row to row.
  const SceneSnapshot scene = scene_of({plane({0, 0, 2.0}, {0, 0, -1}, 0.7),
                                        testing::box(Eigen::Isometry3d(Eigen::Translation3d(-0.5, 0, 1.2)),
                                                     Eigen::Vector3d(0.5, 0.5, 0.05))});
  SensorModel sensor;
  sensor.flying_pixels = false;
  sensor.axial_noise = false;
  auto edge_columns = [&](const SensorModel& model) {
    const RenderResult r = Renderer(Intrinsics::kinect_v2(), model).render(scene, kIdentity);
    std::vector<int> columns;
    for (int v = 150; v < 260; ++v) {
      int last_near = -1;
      for (int u = 0; u < 512; ++u) {
        if (r.frame.depth.at(u, v) != 0 && r.frame.depth.at(u, v) < 1500) last_near = u;
      }
      columns.push_back(last_near);
    }
    return columns;
  };
  const std::vector<int> jittered = edge_columns(sensor);
  sensor.lateral_noise_px = 0.0;
  const std::vector<int> exact = edge_columns(sensor);
  int moved = 0;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    EXPECT_LE(std::abs(jittered[k] - exact[k]), 2);  // clamped to 3 sigma = 1.5 px
    moved += jittered[k] != exact[k];
  }
  EXPECT_GT(moved, 20);
}

}  // namespace
}  // namespace recal::sim
