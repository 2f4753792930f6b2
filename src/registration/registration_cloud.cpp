#include "recal/registration/engine/registration_cloud.hpp"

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
  const bool own_covariances = attributes.covariances && cloud.has_covariances();
  // Pass 1: which points are usable, and the elements kept (every pixel of a grid, the usable points otherwise).
  const std::size_t n = cloud.size();
  std::vector<std::uint8_t> ok(n);
  for (std::size_t i = 0; i < n; ++i) {
    bool usable = cloud.is_valid(i) && finite(cloud.points[i]);
    if (want_normals) usable = usable && finite(cloud.normals[i]) && cloud.normals[i].squaredNorm() > 0.25f;
    if (own_covariances) usable = usable && cloud.covariances[i].allFinite();
    ok[i] = usable;
    usable_ += usable;
  }
  if (!grid_layout) {
    source_index.resize(usable_);
    for (std::size_t i = 0, k = 0; i < n; ++i) {
      if (ok[i]) source_index[k++] = static_cast<std::uint32_t>(i);
    }
  }
  const auto input_of = [&](std::size_t k) -> std::size_t { return grid_layout ? k : source_index[k]; };
  // Pass 2: the attributes of each element, NaN for a pixel without a usable point.
  const std::size_t m = grid_layout ? n : usable_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  x.resize(m);
  y.resize(m);
  z.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = input_of(k);
    // Subtract in double: the float input may be far from the origin, the centred value is small.
    const Eigen::Vector3d p = cloud.points[i].cast<double>() - centre;
    x[k] = ok[i] ? static_cast<float>(p.x()) : nan;
    y[k] = ok[i] ? static_cast<float>(p.y()) : nan;
    z[k] = ok[i] ? static_cast<float>(p.z()) : nan;
  }
  auto unit_normal = [&](std::size_t i) -> Eigen::Vector3f {
    return want_normals ? Eigen::Vector3f(cloud.normals[i].normalized()) : Eigen::Vector3f::Zero();
  };
  if (attributes.covariances) {
    for (auto& c : cov) c.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = input_of(k);
      Eigen::Matrix3f C = Eigen::Matrix3f::Constant(nan);
      if (ok[i] && own_covariances) {
        C = cloud.covariances[i];
      } else if (ok[i]) {
        // Segal et al. 2009, sec. III-B: the covariance of a plane patch, epsilon along the normal, 1 in the plane.
        const Eigen::Vector3f normal = unit_normal(i);
        C = Eigen::Matrix3f::Identity() - (1.0f - plane_epsilon) * normal * normal.transpose();
      }
      cov[0][k] = C(0, 0), cov[1][k] = C(0, 1), cov[2][k] = C(0, 2);
      cov[3][k] = C(1, 1), cov[4][k] = C(1, 2), cov[5][k] = C(2, 2);
    }
  }
  if (grid_layout) {
    width = cloud.width;
    height = cloud.height;
  }
  if (attributes.normals) {
    planes.assign(4 * (m + 1), 0.0f);  // the last row stays zero
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = input_of(k);
      const Eigen::Vector3f normal = ok[i] ? unit_normal(i) : Eigen::Vector3f::Constant(nan);
      float* row = planes.data() + 4 * k;
      row[0] = normal.x(), row[1] = normal.y(), row[2] = normal.z();
      row[3] = static_cast<float>(static_cast<double>(normal.x()) * x[k] + static_cast<double>(normal.y()) * y[k] +
                                  static_cast<double>(normal.z()) * z[k]);  // NaN for an unusable pixel
    }
  }
}

Eigen::Matrix3d RegistrationCloud::covariance(std::size_t i) const {
  Eigen::Matrix3d C;
  C << cov[0][i], cov[1][i], cov[2][i], cov[1][i], cov[3][i], cov[4][i], cov[2][i], cov[4][i], cov[5][i];
  return C;
}

}  // namespace recal
