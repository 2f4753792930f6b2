#pragma once
// Solving and inverting 6x6 tangent-space matrices in the scale-normalised space (internal).
//
// Rotation and translation have different units, so H is first brought to S H S with S = diag(1/L x3, 1 x3)
// (rotation as displacement at the data's length scale L); directions whose eigenvalue there is below
// kRankTolerance of the largest carry no information and get no step (and no variance).

#include <Eigen/Eigenvalues>

#include "recal/core/pose.hpp"

namespace recal::detail {

inline constexpr double kRankTolerance = 1e-9;

inline Vector6d tangent_scale(double length_scale_m) {
  Vector6d s;
  s << 1.0 / length_scale_m, 1.0 / length_scale_m, 1.0 / length_scale_m, 1, 1, 1;
  return s;
}

/// H^+ computed as S (S H S)^+ S. Zero when H has no positive eigenvalue.
inline Matrix6d pseudo_inverse(const Matrix6d& H, double length_scale_m) {
  if (!H.allFinite()) return Matrix6d::Zero();
  const Vector6d s = tangent_scale(length_scale_m);
  const Matrix6d normalised = s.asDiagonal() * H * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (normalised + normalised.transpose()));
  if (solver.info() != Eigen::Success) return Matrix6d::Zero();
  const Vector6d lambda = solver.eigenvalues();
  const double largest = lambda(5);
  if (!(largest > 0)) return Matrix6d::Zero();
  Vector6d inverse;
  for (int k = 0; k < 6; ++k) inverse(k) = lambda(k) > kRankTolerance * largest ? 1.0 / lambda(k) : 0.0;
  const Matrix6d& V = solver.eigenvectors();
  return s.asDiagonal() * (V * inverse.asDiagonal() * V.transpose()) * s.asDiagonal();
}

/// x = H^+ rhs; false when the result is not finite or H has no information at all.
inline bool pseudo_solve(const Matrix6d& H, const Vector6d& rhs, double length_scale_m, Vector6d& x) {
  const Matrix6d inverse = pseudo_inverse(H, length_scale_m);
  if (inverse.isZero(0.0)) return false;
  x = inverse * rhs;
  return x.allFinite();
}

}  // namespace recal::detail
