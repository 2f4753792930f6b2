#include "recal/registration/registration_cloud.hpp"

#include <cmath>
#include <limits>

#include "recal/core/error.hpp"

namespace recal {

namespace {

bool finite(const Eigen::Vector3f& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

}  // namespace

RegistrationCloud::RegistrationCloud(const PointCloud& cloud, const Eigen::Vector3d& centre_m,
                                     const CloudAttributes& attributes, Layout layout, const std::string& context,
                                     float plane_epsilon)
    : centre(centre_m) {
  cloud.check_consistent(context);
  const bool want_normals = attributes.normals || (attributes.covariances && !cloud.has_covariances());
  if (want_normals && !cloud.has_normals() && !cloud.empty()) {
    throw Error(context, attributes.normals ? "the method needs normals; the cloud has none"
                                            : "the method needs covariances (or normals to derive them); the cloud "
                                              "has neither",
                ErrorKind::kUsage);
  }
  if (layout == Layout::kGrid && !cloud.organized()) {
    throw Error(context, "an organized cloud (pixel grid) is needed here; this one is unorganized",
                ErrorKind::kUsage);
  }
  const bool grid_layout = layout == Layout::kGrid;
  const std::size_t n = cloud.size();
  const std::size_t reserve = grid_layout ? n : cloud.count_valid();
  x.reserve(reserve);
  y.reserve(reserve);
  z.reserve(reserve);
  source_index.reserve(reserve);
  if (attributes.normals) {
    nx.reserve(reserve);
    ny.reserve(reserve);
    nz.reserve(reserve);
  }
  if (attributes.covariances) {
    for (auto& c : cov) c.reserve(reserve);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3d cd = centre;
  for (std::size_t i = 0; i < n; ++i) {
    bool ok = cloud.is_valid(i) && finite(cloud.points[i]);
    if (ok && want_normals) ok = finite(cloud.normals[i]) && cloud.normals[i].squaredNorm() > 0.25f;
    if (ok && attributes.covariances && cloud.has_covariances()) ok = cloud.covariances[i].allFinite();
    if (!ok && !grid_layout) continue;
    source_index.push_back(static_cast<std::uint32_t>(i));
    if (!ok) {
      x.push_back(nan);
      y.push_back(nan);
      z.push_back(nan);
      if (attributes.normals) {
        nx.push_back(nan);
        ny.push_back(nan);
        nz.push_back(nan);
      }
      if (attributes.covariances) {
        for (auto& e : cov) e.push_back(nan);
      }
      continue;
    }
    ++usable_;
    // Subtract in double: the float input may be far from the origin, the centred value is small.
    const Eigen::Vector3d p = cloud.points[i].cast<double>() - cd;
    x.push_back(static_cast<float>(p.x()));
    y.push_back(static_cast<float>(p.y()));
    z.push_back(static_cast<float>(p.z()));
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
    if (want_normals) normal = cloud.normals[i].normalized();
    if (attributes.normals) {
      nx.push_back(normal.x());
      ny.push_back(normal.y());
      nz.push_back(normal.z());
    }
    if (attributes.covariances) {
      Eigen::Matrix3f C;
      if (cloud.has_covariances()) {
        C = cloud.covariances[i];
      } else {
        // Segal et al. 2009, sec. III-B: the covariance of a plane patch, epsilon along the normal, 1 in the plane.
        C = Eigen::Matrix3f::Identity() - (1.0f - plane_epsilon) * normal * normal.transpose();
      }
      cov[0].push_back(C(0, 0));
      cov[1].push_back(C(0, 1));
      cov[2].push_back(C(0, 2));
      cov[3].push_back(C(1, 1));
      cov[4].push_back(C(1, 2));
      cov[5].push_back(C(2, 2));
    }
  }
  if (grid_layout) {
    width = cloud.width;
    height = cloud.height;
  }
  if (attributes.normals) {
    planes.assign(4 * (x.size() + 1), 0.0f);  // the last row stays zero
    for (std::size_t i = 0; i < x.size(); ++i) {
      float* row = planes.data() + 4 * i;
      row[0] = nx[i], row[1] = ny[i], row[2] = nz[i];
      row[3] = static_cast<float>(static_cast<double>(nx[i]) * x[i] + static_cast<double>(ny[i]) * y[i] +
                                  static_cast<double>(nz[i]) * z[i]);  // NaN for an unusable pixel
    }
  }
}

Eigen::Matrix3d RegistrationCloud::covariance(std::size_t i) const {
  Eigen::Matrix3d C;
  C << cov[0][i], cov[1][i], cov[2][i], cov[1][i], cov[3][i], cov[4][i], cov[2][i], cov[4][i], cov[5][i];
  return C;
}

}  // namespace recal
