#include "recal/core/ray_table.hpp"

#include <string>
#include <utility>

#include "recal/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace recal {

RayTable::RayTable(const Intrinsics& intrinsics, std::vector<float> x, std::vector<float> y)
    : intrinsics_(intrinsics), x_(std::move(x)), y_(std::move(y)) {
  intrinsics.validate("ray table");
  const std::size_t n = static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  if (x_.size() != n || y_.size() != n) {
    throw Error("ray table: " + std::to_string(x_.size()) + " and " + std::to_string(y_.size()) +
                " rays given for a " + std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height) +
                " camera");
  }
}

RayTable::RayTable(const Intrinsics& intrinsics) : intrinsics_(intrinsics) {
  intrinsics.validate("ray table");
  const std::size_t n = static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  x_.resize(n);
  y_.resize(n);
  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      const Eigen::Vector3d r = intrinsics.unproject(Eigen::Vector2d(u, v));
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) +
                            static_cast<std::size_t>(u);
      x_[i] = static_cast<float>(r.x());
      y_[i] = static_cast<float>(r.y());
    }
  }
}

Eigen::Vector3f RayTable::ray_bilinear(double u, double v) const {
  const double uc = std::clamp(u, 0.0, static_cast<double>(width() - 1));
  const double vc = std::clamp(v, 0.0, static_cast<double>(height() - 1));
  const int u0 = std::min(static_cast<int>(std::floor(uc)), width() - 2 < 0 ? 0 : width() - 2);
  const int v0 = std::min(static_cast<int>(std::floor(vc)), height() - 2 < 0 ? 0 : height() - 2);
  const int u1 = std::min(u0 + 1, width() - 1), v1 = std::min(v0 + 1, height() - 1);
  const float a = static_cast<float>(uc - u0), b = static_cast<float>(vc - v0);
  const Eigen::Vector3f top = (1 - a) * ray(u0, v0) + a * ray(u1, v0);
  const Eigen::Vector3f bottom = (1 - a) * ray(u0, v1) + a * ray(u1, v1);
  return (1 - b) * top + b * bottom;
}

}  // namespace recal
