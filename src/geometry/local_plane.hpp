#pragma once
// Principal component analysis of a small neighbourhood: the plane fit behind normals and GICP covariances.
//
// Offsets are taken from an anchor inside the neighbourhood (the query point) and accumulated in double, so a
// patch 4 m from the origin is fitted as accurately as one at the origin: the sums only see millimetre- to
// centimetre-sized numbers and the one-pass formula cov = E[d d^T] - E[d] E[d]^T does not cancel catastrophically.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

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
///
/// Only the normal is needed (the GICP covariance is built from it), so instead of a full eigendecomposition:
/// the smallest eigenvalue is the smallest root of the characteristic polynomial
///   f(l) = l^3 - c2 l^2 + c1 l - c0   (c2 = tr C, c1 = sum of principal 2x2 minors, c0 = det C),
/// found by Newton's method from l = 0. C is positive semi-definite, so 0 <= l_min <= tr C / 3, where f is increasing
/// and concave: every Newton step stays below the root and the iteration converges monotonically (quadratically for
/// a simple root, in 2-4 steps on a planar patch where l_min is near 0). The other two eigenvalues follow from Vieta.
/// The normal is the kernel of C - l_min I, the longest cross product of two of its rows. No trigonometry, and
/// exact to ~1e-15 rad on planar patches; tests/geometry/normals_test.cpp checks it against Eigen's iterative solver.
inline bool fit_local_plane(const OffsetMoments& moments, int min_points, LocalPlane& out) {
  if (moments.count() < min_points || moments.count() < 3) return false;
  const Eigen::Matrix3d& C = out.covariance = moments.covariance();
  const double c2 = C.trace();
  if (!(c2 > 0)) return false;  // all points coincide
  const double c1 = C(0, 0) * C(1, 1) - C(0, 1) * C(0, 1) + C(0, 0) * C(2, 2) - C(0, 2) * C(0, 2) +
                    C(1, 1) * C(2, 2) - C(1, 2) * C(1, 2);
  const double c0 = C.determinant();
  double l = 0;
  for (int iteration = 0; iteration < 64; ++iteration) {
    const double f = ((l - c2) * l + c1) * l - c0;
    const double df = (3.0 * l - 2.0 * c2) * l + c1;
    if (!(df > 0)) break;  // a double root at l (a line) or rounding at the root
    const double step = -f / df;
    if (!(step > 1e-16 * c2)) break;  // converged (rounding can make the last step zero or negative)
    l += step;
  }
  // Remaining pair: l1 + l2 = c2 - l, l1 l2 = c1 - l (l1 + l2).
  const double sum = c2 - l, product = std::max(0.0, c1 - l * sum);
  const double half_gap = std::sqrt(std::max(0.0, 0.25 * sum * sum - product));
  const double largest = 0.5 * sum + half_gap, middle = 0.5 * sum - half_gap;
  out.eigenvalues = Eigen::Vector3d(l, middle, largest);
  if (!(middle > kCollinearEigenvalueRatio * largest)) return false;

  const Eigen::Matrix3d M = C - l * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c01 = M.row(0).cross(M.row(1)), c02 = M.row(0).cross(M.row(2)),
                        c12 = M.row(1).cross(M.row(2));
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& best = (n01 >= n02 && n01 >= n12) ? c01 : (n02 >= n12 ? c02 : c12);
  const double best_sq = std::max({n01, n02, n12});
  if (!(best_sq > 0)) return false;
  out.normal = best / std::sqrt(best_sq);
  return out.normal.allFinite();
}

}  // namespace recal::detail
