#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/registration/fpfh.hpp"
#include "recal/registration/fpfh_matching.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

// A surface with varied shape, sampled at ~5 mm with exact normals (up, towards +z): a plane with a spherical cap
// and a cylindrical ridge on it, so that descriptors differ from place to place. `labels` (when given) receives
// 0 (plane), 1 (cap) or 2 (ridge) per point.
PointCloud make_shapes(unsigned seed, std::vector<int>* labels = nullptr) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.0015f, 0.0015f);
  PointCloud cloud;
  for (float x = -0.15f; x <= 0.15f; x += 0.005f) {
    for (float y = -0.15f; y <= 0.15f; y += 0.005f) {
      const float px = x + jitter(rng), py = y + jitter(rng);
      Eigen::Vector3f p(px, py, 0), n(0, 0, 1);
      int label = 0;
      const float cap_r = 0.06f, cap_dx = px + 0.06f, cap_dy = py - 0.05f;
      const float ridge_r = 0.03f, ridge_dx = px - 0.08f;
      if (cap_dx * cap_dx + cap_dy * cap_dy < cap_r * cap_r) {
        // Sphere of radius 0.08 m whose centre is 0.0529 m below the plane: a cap of radius 0.06 m.
        const Eigen::Vector3f centre(-0.06f, 0.05f, -std::sqrt(0.08f * 0.08f - cap_r * cap_r));
        p.z() = centre.z() + std::sqrt(0.08f * 0.08f - cap_dx * cap_dx - cap_dy * cap_dy);
        n = (p - centre).normalized();
        label = 1;
      } else if (std::abs(ridge_dx) < ridge_r && py < 0.1f) {
        p.z() = std::sqrt(ridge_r * ridge_r - ridge_dx * ridge_dx);
        n = Eigen::Vector3f(ridge_dx, 0, p.z()).normalized();
        label = 2;
      }
      if (labels) labels->push_back(label);
      cloud.push_back(p);
      cloud.normals.push_back(n);
    }
  }
  return cloud;
}

// |a_i - b_i| / |a_i| over the points with a descriptor in both, ascending.
std::vector<float> sorted_relative_differences(const FpfhFeatures& a, const FpfhFeatures& b) {
  std::vector<float> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.valid[i] || !b.valid[i]) continue;
    const auto c = static_cast<Eigen::Index>(i);
    out.push_back((a.descriptors.col(c) - b.descriptors.col(c)).norm() / a.descriptors.col(c).norm());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(PairFeature, MatchesHandComputedAngles) {
  PairFeature f;
  // n_b tilted 45 degrees towards +x about y: the Darboux frame is u = z, v = y, w = -x.
  ASSERT_TRUE(pair_feature({0, 0, 0}, {0, 0, 1}, {0.1f, 0, 0}, Eigen::Vector3f(1, 0, 1).normalized(), f));
  EXPECT_NEAR(f.alpha, 0, 1e-6);
  EXPECT_NEAR(f.phi, 0, 1e-6);
  EXPECT_NEAR(f.theta, -kPi / 4, 1e-6);
  EXPECT_NEAR(f.distance_m, 0.1, 1e-7);
  // n_b tilted 30 degrees towards +y about x: alpha = v . n_t = sin 30.
  ASSERT_TRUE(pair_feature({0, 0, 0}, {0, 0, 1}, {0.1f, 0, 0}, {0, 0.5f, std::sqrt(3.0f) / 2}, f));
  EXPECT_NEAR(f.alpha, 0.5, 1e-6);
  EXPECT_NEAR(f.phi, 0, 1e-6);
  EXPECT_NEAR(f.theta, 0, 1e-6);
  // No frame for coincident points or a normal along the line.
  EXPECT_FALSE(pair_feature({0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, f));
  EXPECT_FALSE(pair_feature({0, 0, 0}, {1, 0, 0}, {0.1f, 0, 0}, {1, 0, 0}, f));
}

TEST(PairFeature, DoesNotDependOnOrderOrPose) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  const Eigen::Isometry3d T = make_pose_rpy(1.0, -0.5, 2.0, Eigen::Vector3d(3, -1, 2));
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f pa(u(rng), u(rng), u(rng)), pb(u(rng), u(rng), u(rng));
    const Eigen::Vector3f na = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3f nb = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    PairFeature ab, ba, moved;
    ASSERT_TRUE(pair_feature(pa, na, pb, nb, ab));
    ASSERT_TRUE(pair_feature(pb, nb, pa, na, ba));
    ASSERT_TRUE(pair_feature(R * pa + t, R * na, R * pb + t, R * nb, moved));
    for (const PairFeature* g : {&ba, &moved}) {
      EXPECT_NEAR(g->alpha, ab.alpha, 1e-5);
      EXPECT_NEAR(g->phi, ab.phi, 1e-5);
      EXPECT_NEAR(g->theta, ab.theta, 1e-4);
      EXPECT_NEAR(g->distance_m, ab.distance_m, 1e-5);
    }
  }
}

TEST(Fpfh, PlaneHasAllMassInTheMiddleBins) {
  PointCloud plane;
  for (int x = 0; x < 30; ++x) {
    for (int y = 0; y < 30; ++y) {
      plane.push_back(Eigen::Vector3f(0.005f * x, 0.005f * y, 1.0f));
      plane.normals.emplace_back(0, 0, -1);
    }
  }
  FpfhOptions options;
  options.radius_m = 0.02f;
  const FpfhFeatures f = compute_fpfh(plane, options);
  ASSERT_EQ(f.size(), plane.size());
  EXPECT_EQ(f.count_valid(), plane.size());
  Eigen::VectorXf expected = Eigen::VectorXf::Zero(kFpfhDims);
  for (int block = 0; block < 3; ++block) expected(block * kFpfhBinsPerAngle + kFpfhBinsPerAngle / 2) = 100;
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_LT((f.descriptors.col(static_cast<Eigen::Index>(i)) - expected).norm(), 1e-3) << i;
  }
}

TEST(Fpfh, InvariantToRigidMotion) {
  const PointCloud cloud = make_shapes(1);
  const Eigen::Isometry3d T = make_pose_rpy(kPi / 2, 0.3, -kPi / 2, Eigen::Vector3d(2.0, -3.0, 1.5));
  const PointCloud moved = transformed(cloud, T);
  FpfhOptions options;
  options.radius_m = 0.025f;
  const FpfhFeatures a = compute_fpfh(cloud, options);
  const FpfhFeatures b = compute_fpfh(moved, options);
  ASSERT_EQ(a.valid, b.valid);
  ASSERT_GT(a.count_valid(), cloud.size() * 9 / 10);
  // Rounding of the moved coordinates may move a neighbour across the radius or an angle across a bin edge: allow a
  // few such points, but the typical difference must be tiny against the descriptor norm (~170).
  const std::vector<float> differences = sorted_relative_differences(a, b);
  EXPECT_LT(differences[differences.size() / 2], 1e-5f);
  EXPECT_LT(differences[differences.size() * 99 / 100], 0.01f);
}

TEST(Fpfh, InvariantToRigidMotionOnTheBunnyWithEstimatedNormals) {
  // The whole chain a user runs: normals estimated on each copy (oriented towards each copy's own scanner
  // position), then descriptors; the same point must get the same descriptor after a 90 degree turn and 2 m.
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  PointCloud bunny = read_point_cloud(file);
  const Eigen::Isometry3d T = make_pose(Eigen::Vector3d(1, -1, 0.5), kPi / 2, Eigen::Vector3d(2.0, 0.5, -1.0));
  PointCloud moved = transformed(bunny, T);
  NormalOptions normals;
  normals.k = 15;
  normals.viewpoint = Eigen::Vector3f(0, 0, 1);
  estimate_normals(bunny, normals);
  normals.viewpoint = (T * Eigen::Vector3d(0, 0, 1)).cast<float>();
  estimate_normals(moved, normals);
  FpfhOptions options;
  options.radius_m = 0.03f;
  const FpfhFeatures a = compute_fpfh(bunny, options);
  const FpfhFeatures b = compute_fpfh(moved, options);
  ASSERT_EQ(a.valid, b.valid);
  ASSERT_GT(a.count_valid(), bunny.size() * 9 / 10);
  const std::vector<float> relative = sorted_relative_differences(a, b);
  EXPECT_LT(relative[relative.size() / 2], 1e-4f);
  EXPECT_LT(relative[relative.size() * 95 / 100], 0.02f);
  // Each point's nearest descriptor in the moved copy is its own.
  const std::vector<FeatureMatch> matches = match_features(a, b);
  const auto own = std::count_if(matches.begin(), matches.end(),
                                 [](const FeatureMatch& m) { return m.source == m.target; });
  EXPECT_GT(static_cast<double>(own), 0.95 * static_cast<double>(a.count_valid()));
}

TEST(Fpfh, DescribesShapeNotPosition) {
  // Nearest-descriptor matching between the shapes and a rotated, re-sampled copy pairs points of the same kind of
  // surface: the descriptor separates the plane, the sphere cap and the cylinder ridge. (Within one kind the
  // surface is self-similar, so the exact counterpart cannot be told apart.)
  std::vector<int> labels_a, labels_b;
  const PointCloud cloud = make_shapes(2, &labels_a);
  const Eigen::Isometry3d T = make_pose_rpy(0.2, -0.4, 1.9, Eigen::Vector3d(0.5, 0.25, -1.0));
  const PointCloud other = transformed(make_shapes(3, &labels_b), T);
  FpfhOptions options;
  options.radius_m = 0.025f;
  const FpfhFeatures a = compute_fpfh(cloud, options);
  const FpfhFeatures b = compute_fpfh(other, options);
  const std::vector<FeatureMatch> matches = match_features(a, b);
  ASSERT_GT(matches.size(), 100u);
  // The plane is most of the cloud, so judge the curved points: a cap point must match a cap point, a ridge point a
  // ridge point (chance would give about 1 in 6).
  int curved = 0, same_kind = 0;
  for (const FeatureMatch& m : matches) {
    if (labels_a[m.source] == 0) continue;
    ++curved;
    if (labels_a[m.source] == labels_b[m.target]) ++same_kind;
  }
  ASSERT_GT(curved, 50);
  EXPECT_GT(static_cast<double>(same_kind) / curved, 0.9);
}

TEST(Fpfh, SameDescriptorsWithAnyThreadCount) {
  const PointCloud cloud = make_shapes(4);
  FpfhOptions options;
  options.num_threads = 1;
  const FpfhFeatures one = compute_fpfh(cloud, options);
  options.num_threads = 3;
  const FpfhFeatures three = compute_fpfh(cloud, options);
  EXPECT_EQ(one.valid, three.valid);
  EXPECT_TRUE(one.descriptors == three.descriptors);
}

TEST(Fpfh, PointsWithoutNormalOrNeighboursGetNoDescriptor) {
  PointCloud cloud = make_shapes(5);
  const std::size_t last = cloud.size();
  cloud.push_back(Eigen::Vector3f(5, 5, 5));  // isolated
  cloud.normals.emplace_back(0, 0, 1);
  cloud.normals[10] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const FpfhFeatures f = compute_fpfh(cloud);
  EXPECT_FALSE(f.valid[last]);
  EXPECT_FALSE(f.valid[10]);
  EXPECT_TRUE(f.valid[11]);
  EXPECT_TRUE(f.descriptors.col(static_cast<Eigen::Index>(last)).isZero());
}

TEST(Fpfh, MisuseThrows) {
  PointCloud cloud = make_shapes(6);
  FpfhOptions options;
  options.radius_m = 0;
  EXPECT_THROW(compute_fpfh(cloud, options), Error);
  cloud.normals.clear();
  EXPECT_THROW(compute_fpfh(cloud), Error);
}

TEST(FeatureIndex, AgreesWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 10);
  Eigen::MatrixXf data(kFpfhDims, 500), queries(kFpfhDims, 50);
  for (Eigen::Index i = 0; i < data.size(); ++i) data(i) = u(rng);
  for (Eigen::Index i = 0; i < queries.size(); ++i) queries(i) = u(rng);
  std::vector<std::uint8_t> valid(500, 1);
  for (std::size_t i = 0; i < valid.size(); i += 3) valid[i] = 0;
  const FeatureIndex index(data, valid);
  EXPECT_EQ(index.size(), 500u - 167u);
  EXPECT_EQ(index.dims(), kFpfhDims);
  std::vector<Neighbor> hits;
  for (Eigen::Index q = 0; q < queries.cols(); ++q) {
    std::vector<std::pair<float, std::uint32_t>> all;
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
      if (valid[static_cast<std::size_t>(i)]) {
        all.emplace_back((data.col(i) - queries.col(q)).squaredNorm(), static_cast<std::uint32_t>(i));
      }
    }
    std::sort(all.begin(), all.end());
    ASSERT_EQ(index.knn(queries.col(q).data(), 3, hits), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(hits[static_cast<std::size_t>(k)].index, all[static_cast<std::size_t>(k)].second);
      EXPECT_NEAR(hits[static_cast<std::size_t>(k)].distance_sq, all[static_cast<std::size_t>(k)].first,
                  1e-3f * all[static_cast<std::size_t>(k)].first);
    }
  }
}

TEST(MatchFeatures, MutualAndRatioFilters) {
  // 1-D descriptors. Sources 0 and 1 both prefer target 0, whose nearest source is 0: mutual drops source 1.
  // Source 2's two nearest targets (1.1 and 1.2 away) are almost equally far: the ratio test drops it.
  FpfhFeatures source, target;
  source.descriptors.resize(2, 3);
  source.descriptors << 0.0f, 0.4f, 10.0f, 0.0f, 0.0f, 0.0f;
  source.valid = {1, 1, 1};
  target.descriptors.resize(2, 3);
  target.descriptors << 0.1f, 8.9f, 11.2f, 0.0f, 0.0f, 0.0f;
  target.valid = {1, 1, 1};
  FeatureMatchOptions options;
  options.mutual = false;
  EXPECT_EQ(match_features(source, target, options).size(), 3u);
  options.mutual = true;
  const std::vector<FeatureMatch> mutual = match_features(source, target, options);
  ASSERT_EQ(mutual.size(), 2u);
  EXPECT_EQ(mutual[0].source, 0u);
  EXPECT_EQ(mutual[0].target, 0u);
  EXPECT_EQ(mutual[1].source, 2u);
  EXPECT_EQ(mutual[1].target, 1u);
  options.mutual = false;
  options.max_ratio = 0.8f;
  const std::vector<FeatureMatch> ratio = match_features(source, target, options);
  ASSERT_EQ(ratio.size(), 2u);
  EXPECT_EQ(ratio[0].source, 0u);
  EXPECT_EQ(ratio[1].source, 1u);
}

}  // namespace
}  // namespace recal
