#include "recal/core/depth_noise_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace recal {
namespace {

// A tilted plane 1.0-1.6 m away with a 30 cm step across the middle (depth edges), its noise k times the
// calibration's model, quantised to millimetres like a Kinect v2's depth.
DepthImage noisy_plane(const Calibration& calibration, double k, std::uint32_t seed) {
  DepthImage depth(512, 424, 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const double z = 1.0 + 0.4 * u / depth.width + 0.2 * v / depth.height + (u > depth.width / 2 ? 0.3 : 0.0);
      const double measured = z + k * calibration.depth_noise.sigma_m(z) * gaussian(rng);
      depth.pixels[static_cast<std::size_t>(v) * depth.width + u] =
          static_cast<std::uint16_t>(std::lround(measured / calibration.depth_scale_m));
    }
  }
  return depth;
}

TEST(MeasuredNoiseScale, RecoversHowManyTimesNoisierThanTheModelTheDepthIs) {
  Calibration calibration;
  for (const double k : {1.0, 1.5, 2.0, 3.0}) {
    const double measured = measured_noise_scale(noisy_plane(calibration, k, 7), calibration);
    // Millimetre quantisation adds 1/12 mm^2 to a 1.3-2.1 mm sigma: a few percent at k = 1.
    EXPECT_NEAR(measured, k, 0.08 * k) << k;
  }
  // The structured-light model says this depth is noisier than it is: the scale drops below 1.
  calibration.depth_noise = DepthNoiseModel::structured_light();
  const double under = measured_noise_scale(noisy_plane(Calibration{}, 1.0, 8), calibration);
  EXPECT_LT(under, 0.9);
}

TEST(MeasuredNoiseScale, TooLittleValidDepthGivesZero) {
  Calibration calibration;
  DepthImage depth(512, 424, 0);  // all invalid
  EXPECT_EQ(measured_noise_scale(depth, calibration), 0.0);
  for (int u = 0; u < 100; ++u) depth.pixels[static_cast<std::size_t>(u)] = 1200;  // one short run
  EXPECT_EQ(measured_noise_scale(depth, calibration), 0.0);
}

}  // namespace
}  // namespace recal
