#pragma once
// Point clouds as plain structs of arrays.
//
// Positions are stored in single precision [m] (a depth camera's noise is millimetres; float keeps sub-micrometre
// resolution within its range and halves memory traffic); every estimator accumulates in double and centres the
// data first, so distance from the origin does not cost accuracy.
//
// An organized cloud keeps the pixel grid of the depth image it came from: height > 1, width * height points in
// row-major order, and `valid` marks pixels that had a measurement (invalid points are NaN). An unorganized cloud
// has height == 1, width == size() and an empty `valid` (all points valid).
// Optional attributes are either empty or have one entry per point.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "recal/core/image.hpp"

namespace recal {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;       ///< [m], in the cloud's frame
  std::vector<Eigen::Vector3f> normals;      ///< unit length; empty when not estimated
  std::vector<Eigen::Matrix3f> covariances;  ///< [m^2] local shape, for GICP; empty when not estimated
  std::vector<float> intensities;            ///< IR or PCD intensity; empty when absent
  std::vector<Rgb8> colors;                  ///< empty when absent
  std::vector<std::uint8_t> valid;           ///< organized clouds only: 1 where the pixel had a measurement
  std::size_t width = 0;                     ///< points per row (organized) or size() (unorganized)
  std::size_t height = 1;                    ///< rows; 1 for an unorganized cloud

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool organized() const { return height > 1; }
  bool has_normals() const { return !normals.empty(); }
  bool has_covariances() const { return !covariances.empty(); }
  bool has_intensities() const { return !intensities.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool is_valid(std::size_t i) const { return valid.empty() || valid[i] != 0; }
  /// Number of valid points (size() for unorganized clouds).
  std::size_t count_valid() const;

  /// Appends a point to an unorganized cloud (attributes the cloud already has must be appended by the caller).
  void push_back(const Eigen::Vector3f& p) {
    points.push_back(p);
    width = points.size();
    height = 1;
  }
  /// Throws recal::Error naming `context` unless every attribute is empty or one per point, width * height matches
  /// and organized clouds carry a validity mask.
  void check_consistent(const std::string& context) const;
};

/// Keeps the points (and their attributes) at `indices`, in that order; the result is unorganized.
PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices);
/// Keeps the valid points of an organized cloud; the result is unorganized.
PointCloud drop_invalid(const PointCloud& cloud);
/// Applies T to positions (and rotates normals and covariances); keeps organization.
void transform_in_place(PointCloud& cloud, const Eigen::Isometry3d& T);
/// A transformed copy.
PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T);

}  // namespace recal
