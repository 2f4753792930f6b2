#include "recal/geometry/filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

PointCloud cloud_of(const std::vector<Eigen::Vector3f>& points) {
  PointCloud cloud;
  for (const auto& p : points) cloud.push_back(p);
  return cloud;
}

// A 2x3 organized cloud; pixel 4 is invalid.
PointCloud small_organized() {
  PointCloud cloud;
  cloud.width = 3;
  cloud.height = 2;
  cloud.points = {{0, 0, 1}, {0.1f, 0, 1.2f}, {0.2f, 0, 2.5f}, {0, 0.1f, 0.4f}, {kNan, kNan, kNan}, {0.2f, 0.1f, 1}};
  cloud.valid = {1, 1, 1, 1, 0, 1};
  cloud.intensities = {10, 11, 12, 13, 14, 15};
  return cloud;
}

TEST(Passthrough, KeepsTheRangeInclusiveWithAttributes) {
  const PointCloud out = passthrough(small_organized(), 2, 1.0f, 2.0f);
  EXPECT_FALSE(out.organized());
  ASSERT_EQ(out.size(), 3u);  // z = 1, 1.2, 1 (bounds inclusive); the invalid pixel never passes
  EXPECT_EQ(out.intensities, (std::vector<float>{10, 11, 15}));
  out.check_consistent("test");
  EXPECT_TRUE(passthrough(small_organized(), 0, 1.0f, 0.0f).empty());
  EXPECT_THROW(passthrough(small_organized(), 3, 0, 1), Error);
  EXPECT_THROW(passthrough(small_organized(), 0, kNan, 1), Error);
}

TEST(CropBox, WorldBoxOnACameraCloud) {
  // Camera 1 m above the world origin looking straight down: camera z = -world z, camera y = -world y.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_world_camera.translation() = Eigen::Vector3d(0, 0, 1);
  const PointCloud camera = cloud_of({{0, 0, 1.0f},       // world (0, 0, 0): on the box floor, kept
                                      {0.3f, 0.2f, 0.5f},  // world (0.3, -0.2, 0.5): kept
                                      {0.3f, 0.2f, 1.1f},  // world z = -0.1: below, dropped
                                      {0.9f, 0, 0.5f}});   // world x = 0.9: outside, dropped
  const AlignedBox workspace{Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 0.6)};
  const PointCloud out = crop_box(camera, workspace, T_world_camera);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.points[0], camera.points[0]);  // still in the camera frame
  EXPECT_EQ(out.points[1], camera.points[1]);

  // Infinite bounds: "above the floor" as a half-space.
  const double inf = std::numeric_limits<double>::infinity();
  const AlignedBox above_floor{Eigen::Vector3d(-inf, -inf, -0.05), Eigen::Vector3d(inf, inf, inf)};
  EXPECT_EQ(crop_box(camera, above_floor, T_world_camera).size(), 3u);
  const AlignedBox nan_box{Eigen::Vector3d::Constant(std::nan("")), Eigen::Vector3d::Ones()};
  EXPECT_THROW(crop_box(camera, nan_box), Error);
}

TEST(CropBox, OrientedBox) {
  OrientedBox box;
  box.T_frame_box = make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(45), Eigen::Vector3d(0, 0, 1));
  box.half_size_m = Eigen::Vector3d(1.0, 0.1, 0.1);
  const PointCloud cloud = cloud_of({{0.5f, 0.5f, 1.0f},    // along the box's x axis: inside
                                     {0.5f, -0.5f, 1.0f},   // along its y axis, 0.71 m out: outside
                                     {-0.6f, -0.6f, 1.05f}, // inside
                                     {0.5f, 0.5f, 1.2f}});  // above: outside
  const PointCloud out = crop_box(cloud, box);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.points[0], cloud.points[0]);
  EXPECT_EQ(out.points[1], cloud.points[2]);
}

TEST(MaskOutsideBox, KeepsTheGrid) {
  PointCloud cloud = small_organized();
  cloud.normals.assign(cloud.size(), Eigen::Vector3f::UnitZ());
  cloud.covariances.assign(cloud.size(), Eigen::Matrix3f::Identity());
  const AlignedBox near{Eigen::Vector3d(-1, -1, 0.5), Eigen::Vector3d(1, 1, 1.5)};
  mask_outside_box(cloud, near, Eigen::Isometry3d::Identity());
  EXPECT_EQ(cloud.width, 3u);
  EXPECT_EQ(cloud.height, 2u);
  EXPECT_EQ(cloud.valid, (std::vector<std::uint8_t>{1, 1, 0, 0, 0, 1}));
  EXPECT_FALSE(cloud.points[2].allFinite());
  EXPECT_FALSE(cloud.normals[3].allFinite());
  EXPECT_TRUE(cloud.covariances[2].isZero(0.0f));
  EXPECT_EQ(cloud.points[5], Eigen::Vector3f(0.2f, 0.1f, 1));
  EXPECT_EQ(cloud.intensities[2], 12.0f);
  cloud.check_consistent("test");

  OrientedBox box;
  box.half_size_m = Eigen::Vector3d(0.05, 0.05, 5);
  mask_outside_box(cloud, box);
  EXPECT_EQ(cloud.valid, (std::vector<std::uint8_t>{1, 0, 0, 0, 0, 0}));

  PointCloud unorganized = cloud_of({{0, 0, 1}});
  EXPECT_THROW(mask_outside_box(unorganized, near, Eigen::Isometry3d::Identity()), Error);
}

TEST(VoxelGrid, CentroidsAttributesAndOrder) {
  PointCloud cloud = cloud_of({
      {0.01f, 0.01f, 0.01f},   // voxel (0, 0, 0)
      {0.03f, 0.05f, 0.07f},   // voxel (0, 0, 0)
      {-0.05f, 0.02f, 0.02f},  // voxel (-1, 0, 0): negative coordinates floor downwards
      {0.15f, 0.02f, 0.02f},   // voxel (1, 0, 0)
      {0.02f, 0.02f, 0.15f},   // voxel (0, 0, 1)
      {0.02f, 0.12f, 0.02f},   // voxel (0, 1, 0)
      {0.16f, 0.04f, 0.04f},   // voxel (1, 0, 0)
  });
  cloud.intensities = {1, 3, 5, 7, 9, 11, 13};
  cloud.colors = {{10, 0, 0}, {21, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  cloud.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {kNan, kNan, kNan}, {kNan, kNan, kNan}, {0, 0, 1}, {0, 0, 1}};
  cloud.covariances.assign(cloud.size(), Eigen::Matrix3f::Identity());
  cloud.covariances[1] = 3 * Eigen::Matrix3f::Identity();
  const PointCloud out = voxel_grid(cloud, 0.1f);
  out.check_consistent("test");
  ASSERT_EQ(out.size(), 5u);
  // Order: z slowest, then y, then x: (-1,0,0), (0,0,0), (1,0,0), (0,1,0), (0,0,1).
  EXPECT_TRUE(out.points[0].isApprox(Eigen::Vector3f(-0.05f, 0.02f, 0.02f)));
  EXPECT_TRUE(out.points[1].isApprox(Eigen::Vector3f(0.02f, 0.03f, 0.04f)));
  EXPECT_TRUE(out.points[2].isApprox(Eigen::Vector3f(0.155f, 0.03f, 0.03f)));
  EXPECT_TRUE(out.points[3].isApprox(Eigen::Vector3f(0.02f, 0.12f, 0.02f)));
  EXPECT_TRUE(out.points[4].isApprox(Eigen::Vector3f(0.02f, 0.02f, 0.15f)));
  EXPECT_FLOAT_EQ(out.intensities[1], 2.0f);
  EXPECT_FLOAT_EQ(out.intensities[2], 10.0f);
  EXPECT_EQ(out.colors[1], (Rgb8{16, 0, 0}));  // 15.5 rounds away from zero
  EXPECT_TRUE(out.normals[1].isApprox(Eigen::Vector3f(1, 1, 0).normalized()));
  EXPECT_EQ(out.normals[2], Eigen::Vector3f(0, 0, 1));  // the NaN normal is left out of the mean
  EXPECT_FALSE(out.normals[4].allFinite());             // only a NaN normal: NaN
  EXPECT_TRUE(out.covariances[1].isApprox(2 * Eigen::Matrix3f::Identity()));
}

TEST(VoxelGrid, SkipsInvalidPointsAndRejectsBadVoxels) {
  const PointCloud out = voxel_grid(small_organized(), 10.0f);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out.points[0].isApprox(Eigen::Vector3f(0.1f, 0.04f, 1.22f)));
  EXPECT_FLOAT_EQ(out.intensities[0], 12.2f);
  EXPECT_TRUE(voxel_grid(PointCloud{}, 0.1f).empty());
  EXPECT_THROW(voxel_grid(small_organized(), 0.0f), Error);
  EXPECT_THROW(voxel_grid(small_organized(), kNan), Error);
  // 1e8 voxels per axis needs 81 key bits.
  EXPECT_THROW(voxel_grid(cloud_of({{0, 0, 0}, {1e4f, 1e4f, 1e4f}}), 1e-4f), Error);
}

TEST(VoxelGrid, WideExtentTakesTheComparisonSortWithTheSameResult) {
  // 4096 points (12 index bits) in a 5 cm cluster, plus one 500 m away: 3 x 19 key bits at 1 mm voxels, more than
  // fit beside the index, so the pair sort runs. The cluster's voxels must come out as without the far point.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 0.05f);
  PointCloud cluster;
  for (int i = 0; i < 4096; ++i) cluster.push_back({u(rng), u(rng), u(rng)});
  PointCloud wide = cluster;
  wide.push_back({500.0f, 500.0f, 500.0f});
  const PointCloud near = voxel_grid(cluster, 0.001f);
  const PointCloud far = voxel_grid(wide, 0.001f);
  ASSERT_EQ(far.size(), near.size() + 1);
  for (std::size_t i = 0; i < near.size(); ++i) ASSERT_EQ(far.points[i], near.points[i]) << i;
  EXPECT_EQ(far.points.back(), Eigen::Vector3f(500, 500, 500));
}

// A 20 x 20 grid of 1 cm spacing in the plane z = 1.
PointCloud grid_plane() {
  PointCloud cloud;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) cloud.push_back({0.01f * static_cast<float>(x), 0.01f * static_cast<float>(y), 1});
  }
  return cloud;
}

TEST(StatisticalOutlierRemoval, DropsExactlyThePlantedOutliers) {
  PointCloud cloud = grid_plane();
  const std::vector<Eigen::Vector3f> outliers = {{0.1f, 0.1f, 1.5f}, {-0.4f, 0.1f, 1.0f}, {0.5f, 0.6f, 0.7f}};
  for (const auto& p : outliers) cloud.push_back(p);
  const PointCloud out = statistical_outlier_removal(cloud, 8, 1.0f);
  ASSERT_EQ(out.size(), 400u);
  for (const auto& p : out.points) {
    for (const auto& o : outliers) EXPECT_NE(p, o);
  }
}

TEST(StatisticalOutlierRemoval, FollowsTheMeanPlusSigmaRule) {
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.0f, 0.1f);
  PointCloud cloud;
  for (int i = 0; i < 600; ++i) cloud.push_back({g(rng), g(rng), 1 + g(rng)});
  const int k = 6;
  const float n_sigma = 0.5f;
  // Brute force: mean distance to the k nearest others, then mean + n_sigma * sample stddev.
  std::vector<double> mean_distance;
  for (const auto& p : cloud.points) {
    std::vector<double> d;
    for (const auto& q : cloud.points) {
      if (&q != &p) d.push_back((q - p).cast<double>().norm());
    }
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    mean_distance.push_back(std::accumulate(d.begin(), d.begin() + k, 0.0) / k);
  }
  const double mean = std::accumulate(mean_distance.begin(), mean_distance.end(), 0.0) / 600;
  double var = 0;
  for (double d : mean_distance) var += (d - mean) * (d - mean);
  const double threshold = mean + n_sigma * std::sqrt(var / 599);
  std::vector<Eigen::Vector3f> expected;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // Points within float noise of the threshold could go either way; the sample avoids them.
    ASSERT_GT(std::abs(mean_distance[i] - threshold), 1e-6);
    if (mean_distance[i] <= threshold) expected.push_back(cloud.points[i]);
  }
  const PointCloud out = statistical_outlier_removal(cloud, k, n_sigma);
  EXPECT_EQ(out.points, expected);
  EXPECT_EQ(statistical_outlier_removal(cloud, k, n_sigma, 2).points, expected);
  EXPECT_THROW(statistical_outlier_removal(cloud, 0, 1.0f), Error);
}

TEST(RadiusOutlierRemoval, DropsPointsWithTooFewNeighbours) {
  PointCloud cloud = grid_plane();
  cloud.push_back({0.5f, 0.5f, 1});      // isolated
  cloud.push_back({-0.3f, 0, 1});        // a pair: one neighbour each
  cloud.push_back({-0.3f, 0.005f, 1});
  // Radius 1.5 cm holds the 8 ring neighbours of an interior grid point (diagonal 1.41 cm), 5 of an edge point
  // and 3 of a corner.
  EXPECT_EQ(radius_outlier_removal(cloud, 0.015f, 4).size(), 400u - 4u);
  EXPECT_EQ(radius_outlier_removal(cloud, 0.015f, 3).size(), 400u);
  EXPECT_EQ(radius_outlier_removal(cloud, 0.015f, 1).size(), 402u);  // the pair stays, as in the study's figure 7
  EXPECT_EQ(radius_outlier_removal(cloud, 0.015f, 1, 2).size(), 402u);
  EXPECT_EQ(radius_outlier_removal(cloud, 0.015f, 0).size(), cloud.size());
  // Duplicates count as neighbours.
  const PointCloud twins = cloud_of({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
  EXPECT_EQ(radius_outlier_removal(twins, 0.001f, 2).size(), 3u);
  EXPECT_EQ(radius_outlier_removal(twins, 0.001f, 3).size(), 0u);
  EXPECT_THROW(radius_outlier_removal(cloud, 0.0f, 1), Error);
}

TEST(MedianFilterDepth, HandImage) {
  Calibration calibration;
  calibration.invalid_depth_values = {0, 65535};
  // 4 x 3, raw millimetres; 0 is invalid.
  DepthImage depth(4, 3);
  depth.pixels = {1000, 1010, 0,    1030,  //
                  1002, 5000, 1020, 1040,  //
                  0,    1004, 1006, 65535};
  const DepthImage out = median_filter_depth(depth, calibration, 3);
  // (1, 1): window {1000, 1010, 1002, 5000, 1020, 1004, 1006} sorted -> 1000 1002 1004 1006 1010 1020 5000 -> 1006.
  EXPECT_EQ(out.at(1, 1), 1006);
  // (0, 0): {1000, 1010, 1002, 5000} -> lower median 1002.
  EXPECT_EQ(out.at(0, 0), 1002);
  // (3, 0): {1030, 1020, 1040} -> 1030.
  EXPECT_EQ(out.at(3, 0), 1030);
  // Invalid pixels keep their own code.
  EXPECT_EQ(out.at(2, 0), 0);
  EXPECT_EQ(out.at(3, 2), 65535);
  // (3, 1): {1030, 1020, 1040, 1006} -> 1020 (1030 with 1020 the lower of the middle pair).
  EXPECT_EQ(out.at(3, 1), 1020);

  // With min_valid = 5 the corner (3, 0) has only 3 valid values and becomes invalid (the first invalid code).
  const DepthImage strict = median_filter_depth(depth, calibration, 5);
  EXPECT_EQ(strict.at(3, 0), 0);
  EXPECT_EQ(strict.at(1, 1), 1006);

  // The single-pixel form also answers for an invalid pixel.
  ASSERT_TRUE(median_depth_3x3(depth, calibration, 2, 0, 3).has_value());
  EXPECT_EQ(*median_depth_3x3(depth, calibration, 2, 0, 3), 1030);  // {1010, 1030, 5000, 1020, 1040}
  EXPECT_FALSE(median_depth_3x3(depth, calibration, 3, 0, 5).has_value());
  EXPECT_THROW(median_depth_3x3(depth, calibration, 4, 0), Error);
  EXPECT_THROW(median_filter_depth(depth, calibration, 0), Error);

  // Range limits count as invalid, and are the fallback code when no invalid codes are listed.
  Calibration ranged;
  ranged.invalid_depth_values.clear();
  ranged.depth_range_m = std::make_pair(1.001, 4.5);
  const DepthImage ranged_out = median_filter_depth(depth, ranged, 5);
  EXPECT_EQ(ranged_out.at(0, 0), 1000);  // itself out of range: unchanged
  EXPECT_EQ(ranged_out.at(3, 0), 0);     // 3 valid < 5: invalidated with code 0
  Calibration everything_valid;
  everything_valid.invalid_depth_values.clear();
  EXPECT_THROW(median_filter_depth(depth, everything_valid), Error);
}

}  // namespace
}  // namespace recal
