#pragma once
// Small point clouds the io tests write and read back.

#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <random>

#include "recal/core/point_cloud.hpp"

namespace recal::testing {

/// An unorganized cloud with every attribute a point cloud file can hold.
inline PointCloud full_cloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-2.0f, 2.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.push_back({coordinate(rng), coordinate(rng), coordinate(rng) * 1e-3f});
    Eigen::Vector3f normal(coordinate(rng), coordinate(rng), coordinate(rng) + 3.0f);
    c.normals.push_back(normal.normalized());
    c.colors.push_back({static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
                        static_cast<std::uint8_t>(byte(rng))});
    c.intensities.push_back(coordinate(rng) * 1000.0f);
  }
  // Values whose shortest text is awkward: a denormal, a huge and a negative-zero coordinate.
  if (n > 3) {
    c.points[1].x() = std::numeric_limits<float>::denorm_min();
    c.points[2].y() = 3.4e38f;
    c.points[3].z() = -0.0f;
  }
  return c;
}

/// A 4 x 3 organized cloud with invalid (NaN) pixels.
inline PointCloud organized_cloud() {
  PointCloud c;
  c.width = 4;
  c.height = 3;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < 12; ++i) {
    const bool valid = i % 3 != 1;
    c.points.push_back(valid ? Eigen::Vector3f(0.1f * static_cast<float>(i), -0.2f, 1.5f)
                             : Eigen::Vector3f(nan, nan, nan));
    c.valid.push_back(valid ? 1 : 0);
    c.intensities.push_back(static_cast<float>(i));
  }
  return c;
}

inline bool same_bits(float a, float b) {
  std::uint32_t x, y;
  std::memcpy(&x, &a, 4);
  std::memcpy(&y, &b, 4);
  return x == y;
}

/// Exact equality of everything a file stores (positions of invalid points excepted: they are NaN).
inline ::testing::AssertionResult clouds_identical(const PointCloud& a, const PointCloud& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes " << a.size() << " vs " << b.size();
  if (a.width != b.width || a.height != b.height) return ::testing::AssertionFailure() << "organization differs";
  if (a.valid != b.valid) return ::testing::AssertionFailure() << "validity differs";
  if (a.has_normals() != b.has_normals() || a.has_colors() != b.has_colors() ||
      a.has_intensities() != b.has_intensities()) {
    return ::testing::AssertionFailure() << "attribute sets differ";
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.is_valid(i)) {
      for (int k = 0; k < 3; ++k) {
        if (!same_bits(a.points[i][k], b.points[i][k])) {
          return ::testing::AssertionFailure() << "point " << i << " axis " << k << ": " << a.points[i][k] << " vs "
                                               << b.points[i][k];
        }
      }
    } else if (b.points[i].allFinite()) {
      return ::testing::AssertionFailure() << "invalid point " << i << " is finite";
    }
    if (a.has_normals()) {
      for (int k = 0; k < 3; ++k) {
        if (!same_bits(a.normals[i][k], b.normals[i][k])) return ::testing::AssertionFailure() << "normal " << i;
      }
    }
    if (a.has_colors() && a.colors[i] != b.colors[i]) return ::testing::AssertionFailure() << "colour " << i;
    if (a.has_intensities() && !same_bits(a.intensities[i], b.intensities[i])) {
      return ::testing::AssertionFailure() << "intensity " << i;
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace recal::testing
