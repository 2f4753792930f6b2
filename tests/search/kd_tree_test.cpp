#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "recal/search/kd_tree.hpp"

namespace recal {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  return points;
}

std::vector<Neighbor> brute_force_knn(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q,
                                      std::size_t k) {
  std::vector<Neighbor> all;
  for (std::size_t i = 0; i < points.size(); ++i) {
    all.push_back({static_cast<std::uint32_t>(i), (points[i] - q).squaredNorm()});
  }
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) { return a.distance_sq < b.distance_sq; });
  all.resize(std::min(k, all.size()));
  return all;
}

TEST(KdTree, KnnMatchesBruteForce) {
  const auto points = random_points(3000, 1);
  const KdTree tree(points);
  const auto queries = random_points(200, 2);
  std::vector<Neighbor> found;
  for (const auto& q : queries) {
    for (std::size_t k : {1u, 5u, 20u}) {
      const auto expected = brute_force_knn(points, q, k);
      ASSERT_EQ(tree.knn(q, k, found), k);
      for (std::size_t j = 0; j < k; ++j) {
        EXPECT_NEAR(found[j].distance_sq, expected[j].distance_sq, 1e-6f);
      }
      EXPECT_EQ(found[0].index, expected[0].index);
    }
  }
}

TEST(KdTree, KnnWithLargeKMatchesBruteForce) {
  const auto points = random_points(2000, 11);
  const KdTree tree(points);
  std::vector<Neighbor> found;
  for (const auto& q : random_points(30, 12)) {
    for (std::size_t k : {65u, 100u, 257u}) {
      const auto expected = brute_force_knn(points, q, k);
      ASSERT_EQ(tree.knn(q, k, found), k);
      ASSERT_EQ(found.size(), k);
      for (std::size_t j = 0; j < k; ++j) {
        ASSERT_NEAR(found[j].distance_sq, expected[j].distance_sq, 1e-6f) << j;
        ASSERT_NEAR(found[j].distance_sq, (points[found[j].index] - q).squaredNorm(), 1e-6f);
      }
    }
  }
  // More neighbours asked for than there are points: all of them, closest first.
  const auto few = random_points(10, 13);
  const KdTree small(few);
  ASSERT_EQ(small.knn({0, 0, 0}, 50, found), 10u);
  const auto expected = brute_force_knn(few, {0, 0, 0}, 10);
  for (std::size_t j = 0; j < 10; ++j) EXPECT_EQ(found[j].index, expected[j].index);
}

TEST(KdTree, NearestWithinBoundMatchesBruteForce) {
  const auto points = random_points(3000, 14);
  const KdTree tree(points);
  const float bound_sq = 0.05f * 0.05f;
  for (const auto& q : random_points(300, 15)) {
    const Neighbor expected = brute_force_knn(points, q, 1)[0];
    Neighbor n;
    const bool found = tree.nearest(q, n, bound_sq);
    ASSERT_EQ(found, expected.distance_sq <= bound_sq);
    if (found) {
      EXPECT_EQ(n.index, expected.index);
      EXPECT_FLOAT_EQ(n.distance_sq, expected.distance_sq);
    }
  }
  // A point exactly on the bound is within it.
  const KdTree one(std::vector<Eigen::Vector3f>{{0.5f, 0, 0}});
  Neighbor n;
  EXPECT_TRUE(one.nearest({0, 0, 0}, n, 0.25f));
  EXPECT_FALSE(one.nearest({0, 0, 0}, n, std::nextafter(0.25f, 0.0f)));
}

TEST(KdTree, NearestTwoFindsTheNearestAndTheRunnerUpsDistance) {
  const auto points = random_points(3000, 16);
  const KdTree tree(points);
  for (const float bound : {0.05f, 0.2f}) {
    const float bound_sq = bound * bound;
    for (const auto& q : random_points(300, 17)) {
      const std::vector<Neighbor> expected = brute_force_knn(points, q, 2);
      Neighbor n, single;
      float second_sq = -1;
      const bool found = tree.nearest_two(q, n, second_sq, bound_sq);
      ASSERT_EQ(found, tree.nearest(q, single, bound_sq));
      if (!found) {
        EXPECT_EQ(second_sq, -1.0f);  // untouched
        continue;
      }
      EXPECT_EQ(n.index, single.index);  // the same point nearest() returns
      EXPECT_EQ(n.distance_sq, single.distance_sq);
      EXPECT_EQ(n.index, expected[0].index);
      // The runner-up's distance, or the bound when it lies beyond.
      EXPECT_FLOAT_EQ(second_sq, std::min(expected[1].distance_sq, bound_sq));
    }
  }
}

TEST(KdTree, NearestHonoursMaxDistance) {
  const auto points = random_points(1000, 3);
  const KdTree tree(points);
  Neighbor n;
  const Eigen::Vector3f far(10, 10, 10);
  EXPECT_FALSE(tree.nearest(far, n, 1.0f));
  EXPECT_TRUE(tree.nearest(far, n));
  EXPECT_EQ(n.index, brute_force_knn(points, far, 1)[0].index);
}

TEST(KdTree, RadiusMatchesBruteForce) {
  const auto points = random_points(3000, 4);
  const KdTree tree(points);
  std::vector<Neighbor> found;
  for (const auto& q : random_points(50, 5)) {
    const float r = 0.2f;
    tree.radius(q, r, found);
    std::size_t expected = 0;
    for (const auto& p : points) expected += (p - q).squaredNorm() < r * r;
    EXPECT_EQ(found.size(), expected);
    EXPECT_TRUE(std::is_sorted(found.begin(), found.end(),
                               [](const Neighbor& a, const Neighbor& b) { return a.distance_sq < b.distance_sq; }));
  }
}

TEST(KdTree, UnsortedRadiusFindsTheSameSet) {
  const auto points = random_points(3000, 6);
  const KdTree tree(points);
  std::vector<Neighbor> unsorted, sorted;
  for (const auto& q : random_points(50, 7)) {
    const float r = 0.25f;
    tree.radius(q, r, unsorted, false);
    tree.radius(q, r, sorted, true);
    std::vector<std::uint32_t> expected;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if ((points[i] - q).squaredNorm() < r * r) expected.push_back(static_cast<std::uint32_t>(i));
    }
    std::vector<std::uint32_t> got;
    for (const Neighbor& n : unsorted) {
      got.push_back(n.index);
      EXPECT_FLOAT_EQ(n.distance_sq, (points[n.index] - q).squaredNorm());
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected);
    EXPECT_EQ(sorted.size(), unsorted.size());
  }
}

TEST(KdTree, SkipsInvalidPointsAndReturnsOriginalIndices) {
  PointCloud cloud;
  cloud.width = 3;
  cloud.height = 2;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points = {{nan, nan, nan}, {0, 0, 0}, {nan, nan, nan}, {1, 0, 0}, {5, 5, 5}, {nan, nan, nan}};
  cloud.valid = {0, 1, 0, 1, 0, 0};  // {5,5,5} is finite but marked invalid: it must not be found
  const KdTree tree(cloud);
  EXPECT_EQ(tree.size(), 2u);
  Neighbor n;
  ASSERT_TRUE(tree.nearest({0.9f, 0, 0}, n));
  EXPECT_EQ(n.index, 3u);
  ASSERT_TRUE(tree.nearest({5, 5, 5}, n));
  EXPECT_EQ(n.index, 3u);
}

TEST(KdTree, EmptyTreeFindsNothing) {
  const KdTree tree(std::vector<Eigen::Vector3f>{});
  Neighbor n;
  std::vector<Neighbor> out;
  EXPECT_FALSE(tree.nearest({0, 0, 0}, n));
  EXPECT_EQ(tree.knn({0, 0, 0}, 3, out), 0u);
  EXPECT_EQ(tree.radius({0, 0, 0}, 1.0f, out), 0u);
}

}  // namespace
}  // namespace recal
