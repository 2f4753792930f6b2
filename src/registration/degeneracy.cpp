#include "recal/registration/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>

namespace recal {

namespace {

std::string format_vector(const Eigen::Vector3d& v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "(%.2f, %.2f, %.2f)", v.x() + 0.0, v.y() + 0.0, v.z() + 0.0);
  return buffer;
}

// Eigenvectors have an arbitrary sign; make the largest component positive so reports read the same every run.
Vector6d canonical_sign(Vector6d v) {
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  return v(largest) < 0 ? Vector6d(-v) : v;
}

}  // namespace

DegeneracyReport analyse_degeneracy(const Matrix6d& H, double length_scale_m, double threshold) {
  DegeneracyReport report;
  report.length_scale_m = length_scale_m;
  report.threshold = threshold;
  if (!H.allFinite() || H.isZero(0.0)) return report;

  // S H S with S = diag(1/L, 1/L, 1/L, 1, 1, 1): the rotation coordinates become displacements at distance L.
  Vector6d s;
  s << 1.0 / length_scale_m, 1.0 / length_scale_m, 1.0 / length_scale_m, 1, 1, 1;
  const Matrix6d normalised = s.asDiagonal() * H * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (normalised + normalised.transpose()));
  if (solver.info() != Eigen::Success) return report;
  const Vector6d lambda = solver.eigenvalues();  // ascending
  const double largest = lambda(5);
  if (!(largest > 0)) return report;
  report.analysed = true;
  report.relative_eigenvalues = (lambda / largest).cwiseMax(0.0);
  report.condition_number =
      lambda(0) > 0 ? largest / lambda(0) : std::numeric_limits<double>::infinity();

  int k_degenerate = 0;
  while (k_degenerate < 6 && report.relative_eigenvalues(k_degenerate) < threshold) ++k_degenerate;
  if (k_degenerate > 0) {
    // Inside the unconstrained subspace any basis is as good as another (a plane's three zero eigenvalues can come
    // out as mixtures of its sliding and spinning motions). Rebase it on the eigenvectors of the "rotation share"
    // form Q = V_r^T V_r, which separates pure rotations (share 1) from pure translations (share 0) where they exist.
    const Eigen::MatrixXd V = solver.eigenvectors().leftCols(k_degenerate);
    const Eigen::MatrixXd Q = V.topRows(3).transpose() * V.topRows(3);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> share(Q);
    const Eigen::VectorXd relative = report.relative_eigenvalues.head(k_degenerate);
    for (int m = 0; m < k_degenerate; ++m) {
      const Vector6d v = canonical_sign(V * share.eigenvectors().col(m));
      const Eigen::VectorXd coefficients = V.transpose() * v;
      DegenerateDirection direction;
      direction.relative_eigenvalue = coefficients.cwiseAbs2().dot(relative);  // Rayleigh quotient
      const Eigen::Vector3d rotation = v.head<3>(), translation = v.tail<3>();
      direction.rotation_share = std::min(1.0, rotation.squaredNorm());  // v is unit in the normalised space
      if (rotation.norm() > 1e-9) direction.rotation_axis = rotation.normalized();
      if (translation.norm() > 1e-9) direction.translation = translation.normalized();
      if (direction.rotation_share > 0.9) {
        direction.description = "rotation about " + format_vector(direction.rotation_axis) + " through the centroid";
      } else if (direction.rotation_share < 0.1) {
        direction.description = "translation along " + format_vector(direction.translation);
      } else {
        direction.description = "screw: rotation about " + format_vector(direction.rotation_axis) +
                                " with translation along " + format_vector(direction.translation);
      }
      report.directions.push_back(direction);
    }
  }
  report.degenerate_dofs = static_cast<int>(report.directions.size());
  return report;
}

}  // namespace recal
