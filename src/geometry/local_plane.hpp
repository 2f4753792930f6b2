#pragma once
// Principal component analysis of a small neighbourhood: the plane fit behind normals and GICP covariances.
//
// Offsets are taken from an anchor inside the neighbourhood (the query point) and accumulated in double, so a
// patch 4 m from the origin is fitted as accurately as one at the origin: the sums only see millimetre- to
// centimetre-sized numbers and the one-pass formula cov = E[d d^T] - E[d] E[d]^T does not cancel catastrophically.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace recal::detail {

/// First and second moments of neighbour offsets d = q - anchor [m].
class OffsetMoments {
 public:
  explicit OffsetMoments(const Eigen::Vector3f& anchor) : anchor_(anchor.cast<double>()) {}

  void add(const Eigen::Vector3f& q) {
    const double x = q.x() - anchor_.x(), y = q.y() - anchor_.y(), z = q.z() - anchor_.z();
    sx_ += x;
    sy_ += y;
    sz_ += z;
    sxx_ += x * x;
    sxy_ += x * y;
    sxz_ += x * z;
    syy_ += y * y;
    syz_ += y * z;
    szz_ += z * z;
    ++n_;
  }
  int count() const { return n_; }

  /// Maximum-likelihood sample covariance (1/n) [m^2]; needs count() > 0.
  Eigen::Matrix3d covariance() const {
    const double inv = 1.0 / n_;
    const double mx = sx_ * inv, my = sy_ * inv, mz = sz_ * inv;
    Eigen::Matrix3d C;
    C(0, 0) = sxx_ * inv - mx * mx;
    C(0, 1) = sxy_ * inv - mx * my;
    C(0, 2) = sxz_ * inv - mx * mz;
    C(1, 1) = syy_ * inv - my * my;
    C(1, 2) = syz_ * inv - my * mz;
    C(2, 2) = szz_ * inv - mz * mz;
    C(1, 0) = C(0, 1);
    C(2, 0) = C(0, 2);
    C(2, 1) = C(1, 2);
    return C;
  }

 private:
  Eigen::Vector3d anchor_;
  double sx_ = 0, sy_ = 0, sz_ = 0, sxx_ = 0, sxy_ = 0, sxz_ = 0, syy_ = 0, syz_ = 0, szz_ = 0;
  int n_ = 0;
};

/// The plane through a neighbourhood: unit normal (eigenvector of the smallest eigenvalue, sign arbitrary), the
/// eigenvalues in ascending order [m^2] and the sample covariance.
struct LocalPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// A neighbourhood narrower than this fraction of its length across (ratio of the two largest eigenvalues) is a
/// line (or a point): its normal is undefined. sqrt(1e-6) = 1/1000 in extent, far above float rounding of
/// collinear points (~1e-10) and far below any real surface patch.
constexpr double kCollinearEigenvalueRatio = 1e-6;

/// Fits the plane; false when the normal is undefined (fewer than `min_points`, a point or a line).
/// computeDirect (closed-form roots, eigenvectors from cross products) is exact to ~1e-12 rad on nearly planar
/// patches in double precision (tests/geometry/local_plane_test.cpp compares it with the iterative solver).
inline bool fit_local_plane(const OffsetMoments& moments, int min_points, LocalPlane& out) {
  if (moments.count() < min_points || moments.count() < 3) return false;
  out.covariance = moments.covariance();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(out.covariance, Eigen::ComputeEigenvectors);
  out.eigenvalues = solver.eigenvalues();
  if (!(out.eigenvalues(2) > 0) || !(out.eigenvalues(1) > kCollinearEigenvalueRatio * out.eigenvalues(2))) {
    return false;
  }
  out.normal = solver.eigenvectors().col(0).normalized();
  return out.normal.allFinite();
}

}  // namespace recal::detail
