// Real data: the Stanford bunny as shipped with PCL's tests (bun0.pcd), whose normals were estimated by PCL from the
// 10 nearest neighbours and oriented towards the viewpoint (0, 0, 0). An independent implementation of the same
// estimator must agree point by point.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "recal/core/pose.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

TEST(BunnyNormals, KnnNormalsMatchThePclReferenceNormals) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bun0.pcd");
  const PointCloud reference = read_point_cloud(file);
  ASSERT_EQ(reference.size(), 397u);
  ASSERT_TRUE(reference.has_normals());
  for (int threads : {1, 2}) {
    PointCloud cloud = reference;
    cloud.normals.clear();
    NormalOptions options;
    options.k = 10;
    options.viewpoint = Eigen::Vector3f::Zero();
    options.num_threads = threads;
    estimate_normals(cloud, options);
    double worst = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      ASSERT_TRUE(cloud.normals[i].allFinite()) << i;
      const double c = cloud.normals[i].cast<double>().dot(reference.normals[i].cast<double>().normalized());
      ASSERT_GT(c, 0.0) << "orientation differs at point " << i;
      worst = std::max(worst, std::acos(std::min(1.0, c)));
    }
    // The file stores 8 significant digits; the fits agree to ~0.02 degrees.
    EXPECT_LT(worst, deg_to_rad(0.05)) << threads << " threads";
  }
}

TEST(BunnyNormals, CovariancesShareTheNormalDirection) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bun0.pcd");
  PointCloud cloud = read_point_cloud(file);
  const std::vector<Eigen::Vector3f> reference = cloud.normals;
  cloud.normals.clear();
  CovarianceOptions options;
  options.k = 10;
  estimate_covariances(cloud, options);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // C n = epsilon n for the reference normal n: the thin direction of every covariance is the surface normal.
    const Eigen::Vector3d n = reference[i].cast<double>().normalized();
    const Eigen::Vector3d Cn = cloud.covariances[i].cast<double>() * n;
    EXPECT_LT((Cn - options.plane_epsilon * n).norm(), 1e-3) << i;
  }
}

// Without a viewpoint: the consistent orientation against the side the scanner saw (the scans were taken from the
// +z side, so normals oriented towards (0, 0, 1) stand for it). Signing each normal by the centroid alone turns a
// fifth of them inwards (ears, the neck, the rim of the scan); propagated over the neighbourhood graph and signed
// per connected part, few.
TEST(BunnyNormals, ConsistentOrientationAgreesWithTheScannersSide) {
  for (const char* name : {"pcl_bunny/bun0.pcd", "pcl_bunny/bun4.pcd"}) {
    RECAL_SHARED_DATA_OR_SKIP(file, name);
    PointCloud scanner_side = read_point_cloud(file);
    scanner_side.normals.clear();
    PointCloud consistent = scanner_side;
    NormalOptions options;
    options.k = 30;
    options.max_radius_m = 0.012f;
    options.viewpoint = Eigen::Vector3f(0, 0, 1);
    estimate_normals(scanner_side, options);
    options.orientation = NormalOrientation::kConsistent;
    estimate_normals(consistent, options);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : scanner_side.points) centroid += p.cast<double>();
    centroid /= static_cast<double>(scanner_side.size());
    int with_normal = 0, centroid_disagrees = 0, consistent_disagrees = 0;
    for (std::size_t i = 0; i < scanner_side.size(); ++i) {
      if (!scanner_side.normals[i].allFinite()) continue;
      ++with_normal;
      const Eigen::Vector3d n = scanner_side.normals[i].cast<double>();
      centroid_disagrees += (scanner_side.points[i].cast<double>() - centroid).dot(n) < 0;
      consistent_disagrees += consistent.normals[i].cast<double>().dot(n) < 0;
    }
    EXPECT_GT(centroid_disagrees, 0.15 * with_normal) << name;
    EXPECT_LT(consistent_disagrees, 0.05 * with_normal) << name;
  }
}

}  // namespace
}  // namespace recal
