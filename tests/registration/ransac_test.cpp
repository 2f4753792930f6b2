#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/registration/ransac.hpp"

namespace recal {
namespace {

// Putative matches in a 1 m work volume: the first `num_inliers` follow T (plus Gaussian noise), the rest pair
// independent random points.
struct Matches {
  std::vector<Eigen::Vector3d> source, target;
  std::size_t num_inliers = 0;
};

Matches make_matches(const Eigen::Isometry3d& T, std::size_t count, double outlier_fraction, double noise_m,
                     unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0, noise_m);
  Matches m;
  m.num_inliers = count - static_cast<std::size_t>(outlier_fraction * static_cast<double>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d s(u(rng), u(rng), u(rng) + 1.5);
    m.source.push_back(s);
    if (i < m.num_inliers) {
      m.target.push_back(T * s + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    } else {
      m.target.push_back(T * Eigen::Vector3d(u(rng), u(rng), u(rng) + 1.5));
    }
  }
  return m;
}

// Fraction of the true inliers found, and fraction of the found inliers that are true.
void expect_inlier_set(const RansacResult& r, std::size_t num_true, double min_recall, double min_precision) {
  const auto found_true = std::count_if(r.inliers.begin(), r.inliers.end(),
                                        [&](std::uint32_t i) { return i < num_true; });
  EXPECT_GE(static_cast<double>(found_true) / static_cast<double>(num_true), min_recall);
  ASSERT_FALSE(r.inliers.empty());
  EXPECT_GE(static_cast<double>(found_true) / static_cast<double>(r.inliers.size()), min_precision);
  EXPECT_TRUE(std::is_sorted(r.inliers.begin(), r.inliers.end()));
}

const Eigen::Isometry3d kTruth = make_pose_rpy(0.4, -1.1, 2.5, Eigen::Vector3d(0.8, -1.3, 0.25));

struct OutlierCase {
  double outlier_fraction;
  unsigned seed;
  double max_rotation_deg, max_translation_m, min_precision;
};

class RansacOutliers : public ::testing::TestWithParam<OutlierCase> {};

TEST_P(RansacOutliers, RecoversAKnownPose) {
  const OutlierCase c = GetParam();
  const Matches m = make_matches(kTruth, 300, c.outlier_fraction, 0.002, c.seed);
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
  const RansacResult r = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(r.success);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, kTruth)), c.max_rotation_deg);
  EXPECT_LT(translation_distance_m(r.T_target_source, kTruth), c.max_translation_m);
  expect_inlier_set(r, m.num_inliers, 0.95, c.min_precision);
  // About 3.5 mm RMS for 2 mm noise per axis (sqrt(3) x 2 mm), well below the threshold.
  EXPECT_LT(r.inlier_rmse_m, 0.005);
  // Adaptive stopping: N = log(0.001) / log(1 - w^3) is 52 draws at w = 0.5 and 860 at w = 0.2.
  EXPECT_LT(r.iterations, c.outlier_fraction < 0.6 ? 500 : 5000);
}

INSTANTIATE_TEST_SUITE_P(HalfAndEightyPercentWrong, RansacOutliers,
                         ::testing::Values(OutlierCase{0.5, 1, 0.3, 0.002, 0.98},
                                           OutlierCase{0.8, 2, 0.5, 0.003, 0.95}));

TEST(Ransac, LeastSquaresOnTheInliersBeatsTheMinimalSample) {
  // With noise, a 3-point pose is off by roughly noise / spread; the refit on 150 inliers is an order tighter.
  const Matches m = make_matches(kTruth, 300, 0.5, 0.004, 3);
  RansacOptions options;
  options.inlier_threshold_m = 0.02;
  const RansacResult r = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(r.success);
  EXPECT_LT(translation_distance_m(r.T_target_source, kTruth), 0.0025);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(r.T_target_source, kTruth)), 0.3);
}

TEST(Ransac, EdgeLengthCheckRejectsSamplesNoRigidMotionExplains) {
  // Target = 1.3 x source on a 10 cm grid: every edge is at least 10 cm long, so every sample's edges differ by at
  // least 3 cm, beyond 2 x 1 cm: no sample may reach the solver.
  std::vector<Eigen::Vector3d> source, target;
  for (int x = 0; x < 5; ++x) {
    for (int y = 0; y < 5; ++y) {
      for (int z = 0; z < 4; ++z) {
        source.emplace_back(0.1 * x, 0.1 * y, 1.0 + 0.1 * z);
        target.push_back(1.3 * source.back());
      }
    }
  }
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
  options.max_iterations = 2000;
  const RansacResult checked = ransac_pose(source, target, options);
  EXPECT_FALSE(checked.success);
  EXPECT_EQ(checked.hypotheses, 0);
  EXPECT_EQ(checked.iterations, 2000);

  // The same draws without the check do reach the solver.
  options.edge_length_tolerance = 1e9;
  const RansacResult unchecked = ransac_pose(source, target, options);
  EXPECT_GT(unchecked.hypotheses, 1000);
}

TEST(Ransac, CollinearSamplesAreSkipped) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.02 * i, 0.01 * i, 1.0);
  RansacOptions options;
  options.max_iterations = 500;
  const RansacResult r = ransac_pose(line, line, options);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.hypotheses, 0);
}

TEST(Ransac, SameSeedSameResultOtherSeedSameAnswer) {
  const Matches m = make_matches(kTruth, 300, 0.7, 0.002, 4);
  RansacOptions options;
  options.seed = 42;
  const RansacResult a = ransac_pose(m.source, m.target, options);
  const RansacResult b = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.hypotheses, b.hypotheses);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix());  // bit for bit

  options.seed = 7;
  const RansacResult c = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(c.success);
  EXPECT_LT(translation_distance_m(a.T_target_source, c.T_target_source), 0.002);
}

TEST(Ransac, FailsOnPureNoise) {
  const Matches m = make_matches(kTruth, 300, 1.0, 0.0, 5);
  ASSERT_EQ(m.num_inliers, 0u);
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
  const RansacResult r = ransac_pose(m.source, m.target, options);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.inliers.empty());
  EXPECT_EQ(r.iterations, options.max_iterations);
}

TEST(Ransac, SignificanceCheckRejectsChanceConsensusInDenseClutter) {
  // 600 unrelated pairs packed into a 10 cm cube: with a 1 cm threshold some pose always collects a dozen chance
  // agreements, more than any fixed min_inliers would forbid for real data.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 0.1);
  std::vector<Eigen::Vector3d> source, target;
  for (int i = 0; i < 600; ++i) {
    source.emplace_back(u(rng), u(rng), u(rng));
    target.emplace_back(u(rng), u(rng), u(rng));
  }
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
  options.max_iterations = 20000;
  options.min_inliers = 8;
  const RansacResult unchecked = ransac_pose(source, target, options);
  EXPECT_TRUE(unchecked.success);  // what a bare inlier count accepts
  options.max_false_alarms = 1e-6;
  const RansacResult checked = ransac_pose(source, target, options);
  EXPECT_FALSE(checked.success);
  EXPECT_GT(checked.chance_inliers, 0.5);
  EXPECT_GT(checked.log10_false_alarms, -6);

  // A real consensus passes the same check by a wide margin.
  const Matches m = make_matches(kTruth, 300, 0.8, 0.002, 13);
  const RansacResult real = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(real.success);
  EXPECT_LT(real.log10_false_alarms, -20);
  EXPECT_LT(translation_distance_m(real.T_target_source, kTruth), 0.003);
}

TEST(Ransac, TooFewMatchesIsAStatusNotAnError) {
  const Matches m = make_matches(kTruth, 5, 0.0, 0.0, 6);
  RansacOptions options;  // min_inliers = 6
  EXPECT_FALSE(ransac_pose(m.source, m.target, options).success);
  EXPECT_FALSE(ransac_pose({}, {}, options).success);
  options.min_inliers = 3;
  const RansacResult r = ransac_pose(m.source, m.target, options);
  ASSERT_TRUE(r.success);
  EXPECT_LT(translation_distance_m(r.T_target_source, kTruth), 1e-9);
}

TEST(Ransac, IgnoresNonFinitePairs) {
  Matches m = make_matches(kTruth, 100, 0.3, 0.001, 8);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < m.num_inliers; i += 10) m.target[i] = Eigen::Vector3d(nan, 0, 0);
  const RansacResult r = ransac_pose(m.source, m.target);
  ASSERT_TRUE(r.success);
  EXPECT_LT(translation_distance_m(r.T_target_source, kTruth), 0.002);
  for (std::uint32_t i : r.inliers) EXPECT_TRUE(m.target[i].allFinite());
}

TEST(Ransac, MisuseThrows) {
  const Matches m = make_matches(kTruth, 20, 0.0, 0.0, 9);
  std::vector<Eigen::Vector3d> shorter(m.target.begin(), m.target.end() - 1);
  EXPECT_THROW(ransac_pose(m.source, shorter), Error);
  auto with = [](auto change) {
    RansacOptions o;
    change(o);
    return o;
  };
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.inlier_threshold_m = 0; })), Error);
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.confidence = 1.0; })), Error);
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.min_inliers = 2; })), Error);
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.max_iterations = 0; })), Error);
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.refinement_rounds = 0; })), Error);
  EXPECT_THROW(ransac_pose(m.source, m.target, with([](RansacOptions& o) { o.max_false_alarms = -1; })), Error);
}

}  // namespace
}  // namespace recal
