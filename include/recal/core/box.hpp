#pragma once
// Boxes used as workspaces and crop regions.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace recal {

/// Axis-aligned box in some frame, [m].
struct AlignedBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  bool valid() const { return min.allFinite() && max.allFinite() && (min.array() <= max.array()).all(); }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

/// Box of half extents `half_size_m` centred at the origin of frame `box`, placed by T_frame_box.
struct OrientedBox {
  Eigen::Isometry3d T_frame_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();

  bool contains(const Eigen::Vector3d& p_frame) const {
    const Eigen::Vector3d p_box = T_frame_box.inverse() * p_frame;
    return (p_box.cwiseAbs().array() <= half_size_m.array()).all();
  }
};

}  // namespace recal
