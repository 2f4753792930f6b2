#include "recal/geometry/normals.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "geometry/synthetic_scenes.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {
namespace {

double angle_between(const Eigen::Vector3f& a, const Eigen::Vector3d& b) {
  const double c = a.cast<double>().normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Random points on the plane through `origin` with unit normal `n`, within `extent` of origin in the plane,
// displaced along n by Gaussian noise of `noise_m`.
PointCloud noisy_plane(const Eigen::Vector3d& origin, const Eigen::Vector3d& n, double extent, double noise_m,
                       std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::normal_distribution<double> g(0.0, noise_m > 0 ? noise_m : 1.0);
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  PointCloud cloud;
  for (std::size_t i = 0; i < count; ++i) {
    const double noise = noise_m > 0 ? g(rng) : 0.0;
    cloud.push_back((origin + u(rng) * a + u(rng) * b + noise * n).cast<float>());
  }
  return cloud;
}

TEST(Normals, KnnOnTiltedPlaneFarFromOriginAreExactAndFaceTheViewpoint) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, -1.0).normalized();
  const Eigen::Vector3d origin(0.8, -0.6, 3.5);
  PointCloud cloud = noisy_plane(origin, n, 0.5, 0.0, 4000, 1);
  NormalOptions options;
  options.viewpoint = Eigen::Vector3f::Zero();
  estimate_normals(cloud, options);
  ASSERT_EQ(cloud.normals.size(), cloud.size());
  const Eigen::Vector3d towards_camera = (n.dot(-origin) > 0) ? n : Eigen::Vector3d(-n);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_TRUE(cloud.normals[i].allFinite());
    EXPECT_NEAR(cloud.normals[i].norm(), 1.0f, 1e-6f);
    // Only float rounding of the positions (~2e-7 m at 3.5 m over a 2 cm patch) tilts the fit.
    EXPECT_LT(angle_between(cloud.normals[i], towards_camera), 1e-4) << i;
  }
}

// The smallest-eigenvalue direction of the 1/n covariance of the k nearest neighbours of each sampled point, from
// Eigen's iterative (QR) solver on a brute-force neighbourhood: the reference for the closed-form estimate.
void expect_matches_iterative_solver(const PointCloud& cloud, int k, double tolerance_rad) {
  const auto kk = static_cast<std::size_t>(k);
  for (std::size_t i = 0; i < cloud.size(); i += 17) {
    ASSERT_TRUE(cloud.normals[i].allFinite());
    std::vector<std::pair<float, std::size_t>> by_distance;
    for (std::size_t j = 0; j < cloud.size(); ++j) {
      by_distance.push_back({(cloud.points[j] - cloud.points[i]).squaredNorm(), j});
    }
    std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) mean += cloud.points[by_distance[j].second].cast<double>();
    mean /= k;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) {
      const Eigen::Vector3d d = cloud.points[by_distance[j].second].cast<double>() - mean;
      C += d * d.transpose();
    }
    const Eigen::Vector3d reference = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0);
    const double angle = angle_between(cloud.normals[i], reference);
    EXPECT_LT(std::min(angle, kPi - angle), tolerance_rad) << i;
  }
}

TEST(Normals, ClosedFormEigenSolverIsAccurateOnNearlyPlanarPatches) {
  // Micrometre noise on a centimetre patch: eigenvalues 1e-12 against 1e-4. The closed form must lose nothing on
  // flat patches, where the smallest root is close to 0.
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, 0.1, 1.0).normalized();
  PointCloud cloud = noisy_plane(Eigen::Vector3d(0.1, 0.2, 2.0), n, 0.01, 1e-6, 500, 2);
  NormalOptions options;
  options.k = 30;
  estimate_normals(cloud, options);
  expect_matches_iterative_solver(cloud, 30, 1e-6);
}

TEST(Normals, ClosedFormEigenSolverIsAccurateOnThickNeighbourhoods) {
  // A rotated Gaussian blob with axes 5 : 3 : 2 cm: the smallest root is far from 0 and all three are distinct.
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d R = make_pose_rpy(0.4, -0.7, 1.1, Eigen::Vector3d::Zero()).linear();
  PointCloud cloud;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d local(0.05 * g(rng), 0.03 * g(rng), 0.02 * g(rng));
    cloud.push_back((Eigen::Vector3d(0, 0, 1.5) + R * local).cast<float>());
  }
  NormalOptions options;
  options.k = 40;
  estimate_normals(cloud, options);
  expect_matches_iterative_solver(cloud, 40, 1e-6);
}

TEST(Normals, KnnOnSpherePointsRadiallyTowardsAnInsideViewpoint) {
  const Eigen::Vector3d centre(0.2, -0.1, 1.5);
  const double radius = 0.3;
  PointCloud cloud;
  const int count = 20000;
  const double golden = kPi * (3.0 - std::sqrt(5.0));  // Fibonacci sphere: even sampling
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count, r = std::sqrt(1 - z * z), phi = golden * i;
    cloud.push_back((centre + radius * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)).cast<float>());
  }
  NormalOptions options;
  options.viewpoint = centre.cast<float>();
  estimate_normals(cloud, options);
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double e = angle_between(cloud.normals[i], centre - cloud.points[i].cast<double>());
    worst = std::max(worst, e);
    sum += e;
  }
  // 20 neighbours span ~2.3 degrees of arc; the PCA normal of such a cap is radial up to its asymmetry.
  EXPECT_LT(sum / count, deg_to_rad(0.2));
  EXPECT_LT(worst, deg_to_rad(1.0));
}

TEST(Normals, KnnOnCubeFacesAreExactAwayFromTheEdges) {
  // Cube of side 0.2 m sampled on a 5 mm grid per face; the viewpoint is its centre, so normals point inwards.
  const double half = 0.1, h = 0.005;
  const Eigen::Vector3d centre(0, 0, 1.2);
  PointCloud cloud;
  std::vector<Eigen::Vector3d> face_normal;  // inward
  std::vector<int> face_axis;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side : {-1, 1}) {
      for (double a = -half; a <= half + 1e-9; a += h) {
        for (double b = -half; b <= half + 1e-9; b += h) {
          Eigen::Vector3d p;
          p[axis] = side * half;
          p[(axis + 1) % 3] = a;
          p[(axis + 2) % 3] = b;
          cloud.push_back((centre + p).cast<float>());
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n[axis] = -side;
          face_normal.push_back(n);
          face_axis.push_back(axis);
        }
      }
    }
  }
  NormalOptions options;
  options.viewpoint = centre.cast<float>();
  estimate_normals(cloud, options);
  int checked = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>() - centre;
    // Distance to the nearest edge of its face: its two in-face coordinates against the half size.
    const int axis = face_axis[i];
    const double to_edge = std::min(half - std::abs(p[(axis + 1) % 3]), half - std::abs(p[(axis + 2) % 3]));
    if (to_edge > 4 * h) {  // all 20 neighbours (within ~2.6 h) lie on the same face
      EXPECT_LT(angle_between(cloud.normals[i], face_normal[i]), 1e-5) << i;
      ++checked;
    } else {
      // Near an edge the fit blends the faces: still unit length and pointing into the cube.
      EXPECT_NEAR(cloud.normals[i].norm(), 1.0f, 1e-5f);
      EXPECT_GT(cloud.normals[i].cast<double>().dot(-p), 0.0);
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Normals, OrganizedWindowSkipsNeighboursAcrossDepthJumps) {
  // Box top at 1.2 m over a floor at 1.5 m: 30 cm jump, far above max_depth_jump_m. Every pixel, edge pixels
  // included, must get its own surface's normal (0, 0, -1), which points at the camera.
  PointCloud cloud =
      testing::render_cloud(testing::small_camera(), testing::box_on_floor(1.5, 1.2, 0.25, 0.18));
  NormalOptions options;
  estimate_normals(cloud, options);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_TRUE(cloud.normals[i].allFinite()) << i;
    EXPECT_LT(angle_between(cloud.normals[i], Eigen::Vector3d(0, 0, -1)), 1e-5) << i;
  }
  // Without the jump test, pixels along the box edge mix both surfaces and tilt.
  options.max_depth_jump_m = 1.0f;
  estimate_normals(cloud, options);
  double worst = 0;
  for (const auto& normal : cloud.normals) worst = std::max(worst, angle_between(normal, Eigen::Vector3d(0, 0, -1)));
  EXPECT_GT(worst, deg_to_rad(10.0));
}

TEST(Normals, OrganizedTiltedPlaneAndInvalidPixels) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, -1.0).normalized();
  PointCloud cloud = testing::render_cloud(testing::small_camera(), [&](const Eigen::Vector3d& ray) {
    return testing::plane_depth(n, n.dot(Eigen::Vector3d(0, 0, 1.6)), ray);
  });
  // An isolated valid pixel (all neighbours invalid) and an invalid one.
  const std::size_t w = cloud.width;
  for (std::size_t v = 20; v <= 24; ++v) {
    for (std::size_t u = 30; u <= 34; ++u) cloud.valid[v * w + u] = 0;
  }
  cloud.valid[22 * w + 32] = 1;
  cloud.valid[10 * w + 10] = 0;
  cloud.points[10 * w + 10].setConstant(std::numeric_limits<float>::quiet_NaN());
  NormalOptions options;
  options.max_depth_jump_m = 0.2f;  // this small camera's pixels are up to ~6 cm apart on the tilted plane
  estimate_normals(cloud, options);
  EXPECT_FALSE(cloud.normals[22 * w + 32].allFinite());
  EXPECT_FALSE(cloud.normals[10 * w + 10].allFinite());
  EXPECT_FALSE(cloud.normals[21 * w + 31].allFinite());  // invalid pixel
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid[i] || i == 22 * w + 32) continue;
    ASSERT_TRUE(cloud.normals[i].allFinite()) << i;
    EXPECT_LT(angle_between(cloud.normals[i], n), 1e-5) << i;
  }
}

TEST(Normals, UndefinedNeighbourhoodsGetNan) {
  PointCloud line;
  for (int i = 0; i < 50; ++i) line.push_back({0.01f * static_cast<float>(i), 0.5f, 1.0f});
  estimate_normals(line);
  for (const auto& normal : line.normals) EXPECT_FALSE(normal.allFinite());

  PointCloud pair;
  pair.push_back({0, 0, 1});
  pair.push_back({0.01f, 0, 1});
  estimate_normals(pair);
  EXPECT_FALSE(pair.normals[0].allFinite());

  // max_radius_m leaves too few neighbours for a sparse plane.
  PointCloud sparse = noisy_plane(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ(), 1.0, 0.0, 100, 3);
  NormalOptions options;
  options.max_radius_m = 1e-4f;
  estimate_normals(sparse, options);
  for (const auto& normal : sparse.normals) EXPECT_FALSE(normal.allFinite());
}

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// A closed surface with a concave part and a crease: a Fibonacci-sampled sphere of radius 0.3 m whose cap above
// z = 0.8 r is pushed in, a dimple that meets the sphere at a 74-degree fold.
PointCloud dented_sphere(const Eigen::Vector3d& centre) {
  PointCloud cloud;
  const int count = 6000;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count, r = std::sqrt(1 - z * z), phi = golden * i;
    Eigen::Vector3d d(r * std::cos(phi), r * std::sin(phi), z);
    if (d.z() > 0.8) d.z() = 1.6 - d.z();  // the cap above z = 0.8 mirrored inwards: a concave dimple
    cloud.push_back((centre + 0.3 * d).cast<float>());
  }
  return cloud;
}

TEST(Normals, ConsistentOrientationPointsOutOfAClosedSurfaceWhereverItSits) {
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.6, -1.0, 4.0)}) {
    PointCloud cloud = dented_sphere(centre);
    NormalOptions options;
    options.orientation = NormalOrientation::kConsistent;
    options.viewpoint = Eigen::Vector3f(100, 0, 0);  // unused: a fixed point would orient half the sphere inwards
    estimate_normals(cloud, options);
    int outward = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      // Outward normals, on the sphere and in the dimple alike, make an acute angle with the ray from the centre;
      // at the fold, where the fit blends both sides, they may not.
      outward += cloud.normals[i].cast<double>().dot(cloud.points[i].cast<double>() - centre) > 0;
    }
    EXPECT_GT(outward, 0.98 * static_cast<double>(cloud.size())) << centre.transpose();
  }
}

TEST(Normals, ConsistentOrientationMovesWithTheCloud) {
  PointCloud cloud = dented_sphere(Eigen::Vector3d(0.1, 0.2, 0.3));
  const Eigen::Isometry3d motion = make_pose(Eigen::Vector3d(1, -2, 0.5).normalized(), deg_to_rad(80.0),
                                             Eigen::Vector3d(2.6, 0.4, -1.1));
  PointCloud moved = transformed(cloud, motion);
  NormalOptions options;
  options.orientation = NormalOrientation::kConsistent;
  estimate_normals(cloud, options);
  estimate_normals(moved, options);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d expected = motion.linear() * cloud.normals[i].cast<double>();
    ASSERT_GT(moved.normals[i].cast<double>().dot(expected), 0.999) << i;
  }
}

TEST(Normals, ConsistentOrientationKeepsNanNormalsAndRefusesCloudsWithoutNormals) {
  PointCloud cloud = dented_sphere(Eigen::Vector3d::Zero());
  NormalOptions options;
  estimate_normals(cloud, options);
  cloud.normals[7] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  orient_normals_consistently(cloud);
  EXPECT_FALSE(cloud.normals[7].allFinite());
  EXPECT_TRUE(cloud.normals[8].allFinite());
  PointCloud bare = dented_sphere(Eigen::Vector3d::Zero());
  EXPECT_THROW(orient_normals_consistently(bare), Error);
  EXPECT_THROW(orient_normals_consistently(cloud, 0), Error);
  EXPECT_THROW(orient_normals_consistently(cloud, 10, -1.0f), Error);
}

TEST(Normals, ResultsDoNotDependOnThreadCount) {
  PointCloud unorganized = noisy_plane(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0.3, 1).normalized(), 0.5,
                                       0.002, 5000, 4);
  PointCloud organized = testing::render_cloud(testing::small_camera(), testing::box_on_floor(1.5, 1.2, 0.2, 0.1));
  for (PointCloud* cloud : {&unorganized, &organized}) {
    PointCloud one = *cloud, two = *cloud;
    for (int threads : {1, 2}) {
      PointCloud& target = threads == 1 ? one : two;
      NormalOptions normal_options;
      normal_options.num_threads = threads;
      estimate_normals(target, normal_options);
      CovarianceOptions covariance_options;
      covariance_options.num_threads = threads;
      estimate_covariances(target, covariance_options);
    }
    EXPECT_TRUE(bitwise_equal(one.normals, two.normals));
    EXPECT_TRUE(bitwise_equal(one.covariances, two.covariances));
    for (int threads : {1, 2}) {
      PointCloud& target = threads == 1 ? one : two;
      NormalOptions consistent;
      consistent.orientation = NormalOrientation::kConsistent;
      consistent.num_threads = threads;
      estimate_normals(target, consistent);
    }
    EXPECT_TRUE(bitwise_equal(one.normals, two.normals));
  }
}

TEST(Covariances, PlaneRegularisationFollowsSegal) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.4, -1.0).normalized();
  PointCloud cloud = noisy_plane(Eigen::Vector3d(0, 0, 2), n, 0.3, 0.001, 3000, 5);
  CovarianceOptions options;
  options.plane_epsilon = 1e-3f;
  estimate_covariances(cloud, options);
  ASSERT_EQ(cloud.covariances.size(), cloud.size());
  ASSERT_EQ(cloud.normals.size(), cloud.size());  // filled because the cloud had none
  for (std::size_t i = 0; i < cloud.size(); i += 7) {
    const Eigen::Matrix3d C = cloud.covariances[i].cast<double>();
    EXPECT_LT((C - C.transpose()).norm(), 1e-7);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    EXPECT_NEAR(eig.eigenvalues()(0), 1e-3, 1e-6);
    EXPECT_NEAR(eig.eigenvalues()(1), 1.0, 1e-6);
    EXPECT_NEAR(eig.eigenvalues()(2), 1.0, 1e-6);
    // The epsilon direction is the normal, which faces the viewpoint (origin) and lies near the true normal
    // (n itself faces the origin here: n . (0 - p) > 0).
    const Eigen::Vector3d e0 = eig.eigenvectors().col(0);
    EXPECT_NEAR(std::abs(e0.dot(cloud.normals[i].cast<double>())), 1.0, 1e-6);
    EXPECT_GT(cloud.normals[i].dot(-cloud.points[i]), 0.0f);
    EXPECT_LT(angle_between(cloud.normals[i], n), deg_to_rad(15.0));
  }
}

TEST(Covariances, RawSampleCovarianceIsTheWindowCovariance) {
  PointCloud cloud = testing::render_cloud(testing::small_camera(), [](const Eigen::Vector3d& ray) {
    return 1.3 + 0.2 * ray.x() * ray.x();  // a curved surface, so the covariance is not degenerate
  });
  CovarianceOptions options;
  options.plane_epsilon = 0.0f;
  options.window_radius_px = 1;
  options.max_depth_jump_m = 1.0f;  // pixels here are ~3 cm apart: keep the whole window
  estimate_covariances(cloud, options);
  const std::size_t w = cloud.width;
  for (std::size_t v : {1u, 20u, 46u}) {
    for (std::size_t u : {1u, 33u, 62u}) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t dv = 0; dv < 3; ++dv) {
        for (std::size_t du = 0; du < 3; ++du) mean += cloud.points[(v + dv - 1) * w + u + du - 1].cast<double>();
      }
      mean /= 9;
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (std::size_t dv = 0; dv < 3; ++dv) {
        for (std::size_t du = 0; du < 3; ++du) {
          const Eigen::Vector3d d = cloud.points[(v + dv - 1) * w + u + du - 1].cast<double>() - mean;
          C += d * d.transpose() / 9.0;
        }
      }
      EXPECT_LT((cloud.covariances[v * w + u].cast<double>() - C).norm(), 1e-6 * C.norm()) << u << "," << v;
    }
  }
}

TEST(Covariances, KeepsExistingNormalsAndZeroesUndefined) {
  PointCloud cloud = noisy_plane(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ(), 0.2, 0.0, 200, 6);
  cloud.normals.assign(cloud.size(), Eigen::Vector3f(1, 0, 0));
  cloud.push_back({5, 5, 5});  // isolated far point: its k neighbours exist but max_radius_m removes them
  cloud.normals.push_back({1, 0, 0});
  CovarianceOptions options;
  options.max_radius_m = 0.2f;
  estimate_covariances(cloud, options);
  for (const auto& normal : cloud.normals) EXPECT_EQ(normal, Eigen::Vector3f(1, 0, 0));
  EXPECT_TRUE(cloud.covariances.back().isZero(0.0f));
  EXPECT_FALSE(cloud.covariances.front().isZero(0.0f));
}

TEST(Normals, RejectsBadOptions) {
  PointCloud cloud = noisy_plane(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ(), 0.2, 0.0, 50, 7);
  NormalOptions bad;
  bad.k = 0;
  EXPECT_THROW(estimate_normals(cloud, bad), Error);
  CovarianceOptions bad_eps;
  bad_eps.plane_epsilon = -1.0f;
  EXPECT_THROW(estimate_covariances(cloud, bad_eps), Error);
  PointCloud inconsistent = cloud;
  inconsistent.intensities.resize(3);
  EXPECT_THROW(estimate_normals(inconsistent), Error);
}

}  // namespace
}  // namespace recal
