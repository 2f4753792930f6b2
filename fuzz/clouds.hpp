#pragma once
// Point clouds for the PCD and PLY targets: small seed clouds and the exact comparison of a round trip.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "recal/core/point_cloud.hpp"

namespace recal::fuzz {

/// `n` points with every attribute a point cloud file can hold (or positions only).
inline PointCloud seed_cloud(std::size_t n, bool attributes) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i);
    c.push_back({0.25f * t, -0.5f + 0.125f * t, 1.0f + 0.01f * t});
    if (!attributes) continue;
    c.normals.push_back(Eigen::Vector3f(0.1f * t, 0.2f, 1.0f).normalized());
    c.colors.push_back({static_cast<std::uint8_t>(10 * i), 128, static_cast<std::uint8_t>(255 - i)});
    c.intensities.push_back(100.0f * t);
  }
  return c;
}

/// A 3 x 2 organized cloud with two invalid pixels.
inline PointCloud seed_organized_cloud() {
  PointCloud c;
  c.width = 3;
  c.height = 2;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < 6; ++i) {
    const bool valid = i != 1 && i != 4;
    c.points.push_back(valid ? Eigen::Vector3f(0.1f * static_cast<float>(i), 0.2f, 1.5f) : Eigen::Vector3f(nan, nan, nan));
    c.valid.push_back(valid ? 1 : 0);
  }
  return c;
}

/// Equal bits, or both NaN (a text encoding keeps neither a NaN's sign nor its payload).
inline bool same_float(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  std::uint32_t x, y;
  std::memcpy(&x, &a, 4);
  std::memcpy(&y, &b, 4);
  return x == y;
}

inline bool same_vectors(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b,
                         const std::vector<std::uint8_t>& valid) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!valid.empty() && !valid[i]) continue;  // an invalid point's position is not data
    for (int k = 0; k < 3; ++k) {
      if (!same_float(a[i][k], b[i][k])) return false;
    }
  }
  return true;
}

/// What a file stores is the same in both clouds.
inline bool same_cloud(const PointCloud& a, const PointCloud& b) {
  if (a.width != b.width || a.height != b.height || a.valid != b.valid || a.colors != b.colors) return false;
  if (!same_vectors(a.points, b.points, a.valid) || !same_vectors(a.normals, b.normals, {})) return false;
  if (a.intensities.size() != b.intensities.size()) return false;
  for (std::size_t i = 0; i < a.intensities.size(); ++i) {
    if (!same_float(a.intensities[i], b.intensities[i])) return false;
  }
  return true;
}

}  // namespace recal::fuzz
