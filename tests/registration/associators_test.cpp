// Correspondence search: the kd-tree associator against brute force (with the distance gate and mutual matching),
// and the NDT voxel Gaussians.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "recal/registration/engine/kd_tree_associator.hpp"
#include "recal/registration/engine/ndt.hpp"

namespace recal {
namespace {

PointCloud random_cloud(std::size_t n, unsigned seed, float extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) c.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)));
  return c;
}

TEST(KdTreeAssociator, MatchesBruteForceNearestNeighbours) {
  const PointCloud source = random_cloud(400, 1, 0.5f), target = random_cloud(500, 2, 0.5f);
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  const Eigen::Isometry3d T = problem.to_centred(make_pose_rpy(0.1, 0, 0.2, Eigen::Vector3d(0.02, 0, 0)));
  for (bool mutual : {false, true}) {
    const KdTreeAssociator associator(problem, {0.08, mutual});
    Correspondences pairs;
    associator.associate(T, 2, pairs);
    const RegistrationCloud& s = problem.source();
    const RegistrationCloud& t = problem.target();
    std::size_t matched = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d p = T * s.point(i);
      std::size_t best = 0;
      double best_sq = 1e30;
      for (std::size_t j = 0; j < t.size(); ++j) {
        const double d = (p - t.point(j)).squaredNorm();
        if (d < best_sq) best_sq = d, best = j;
      }
      bool expected = best_sq <= 0.08 * 0.08;
      if (expected && mutual) {
        // Is i also the closest source point to the target point it found?
        const Eigen::Vector3d q = T.inverse() * t.point(best);
        std::size_t back = 0;
        double back_sq = 1e30;
        for (std::size_t k = 0; k < s.size(); ++k) {
          const double d = (q - s.point(k)).squaredNorm();
          if (d < back_sq) back_sq = d, back = k;
        }
        expected = back == i;
      }
      ASSERT_EQ(pairs.matched(i), expected) << i << (mutual ? " mutual" : "");
      if (!expected) continue;
      ++matched;
      EXPECT_EQ(pairs.target[i], best);
      EXPECT_NEAR(pairs.distance_sq[i], best_sq, 1e-6);
    }
    EXPECT_GT(matched, 10u);
  }
}

TEST(KdTreeAssociator, ReusingTheLastSearchChangesNoPair) {
  // A sequence of poses as a registration walks it: large steps, micrometre steps, a 2-cycle, a jump back. At every
  // pose the associator that remembers its previous searches must return, bit for bit, what a new one returns.
  const PointCloud source = random_cloud(3000, 3, 0.5f), target = random_cloud(3000, 4, 0.5f);
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 12; ++k) {
    const double s = k < 4 ? 1e-2 / (k + 1) : (k % 2 ? 2e-5 : 1e-6);  // then a swing between two close poses
    poses.push_back(problem.to_centred(make_pose_rpy(0.1 + s, -s, 0.2, Eigen::Vector3d(0.02 + s, 0, 3 * s))));
  }
  poses.push_back(poses.front());
  for (bool mutual : {false, true}) {
    for (int threads : {1, 2}) {
      const KdTreeAssociator remembering(problem, {0.05, mutual});
      std::size_t matched = 0;
      for (const Eigen::Isometry3d& T : poses) {
        Correspondences reused, fresh;
        remembering.associate(T, threads, reused);
        const KdTreeAssociator new_one(problem, {0.05, mutual});
        new_one.associate(T, 1, fresh);
        ASSERT_EQ(reused.target, fresh.target);
        ASSERT_EQ(reused.distance_sq, fresh.distance_sq);
        matched += fresh.count_matched();
      }
      EXPECT_GT(matched, 1000u);
    }
  }
}

TEST(NdtVoxelMap, CellsHoldTheMeanAndCovarianceOfTheirPoints) {
  // 100 points in one cell (conditioned covariance), 3 in another (too few for a Gaussian).
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.01f, 0.09f);
  PointCloud cloud;
  for (int k = 0; k < 100; ++k) cloud.push_back(Eigen::Vector3f(u(rng), u(rng), 0.05f + 0.001f * u(rng)));
  for (int k = 0; k < 3; ++k) cloud.push_back(Eigen::Vector3f(0.55f, 0.55f, 0.55f));
  RegistrationCloud rc(cloud, Eigen::Vector3d::Zero(), {}, RegistrationCloud::Layout::kCompact, "test");
  NdtOptions options;
  options.resolution_m = 0.1;
  const NdtVoxelMap map(rc, options);
  ASSERT_EQ(map.size(), 1u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 100; ++i) mean += rc.point(i);
  mean /= 100;
  EXPECT_LT((map.mean(0) - mean).norm(), 1e-12);
  EXPECT_EQ(map.lookup(Eigen::Vector3d(0.05, 0.05, 0.05)), 0u);
  EXPECT_EQ(map.lookup(Eigen::Vector3d(0.15, 0.05, 0.05)), kNoMatch);
  EXPECT_EQ(map.lookup(Eigen::Vector3d(0.55, 0.55, 0.55)), kNoMatch);  // 3 points: no Gaussian
  // Just across the border the neighbour search still finds the cell.
  EXPECT_EQ(map.find(Eigen::Vector3d(0.105, 0.05, 0.05), true), 0u);
  // The flat cell's covariance was conditioned: its information is finite and bounded by 1/(ratio lambda_max).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(map.information(0));
  EXPECT_GT(eig.eigenvalues()(0), 0);
  EXPECT_LE(eig.eigenvalues()(2) / eig.eigenvalues()(0), 1.0 / options.min_eigenvalue_ratio + 1e-6);
}

}  // namespace
}  // namespace recal
