#include "recal/registration/residual_model.hpp"

#include <Eigen/Eigenvalues>

#include "tangent_solve.hpp"

namespace recal {

bool ResidualModel::solve_step(const LinearSystem& system, double length_scale_m, Vector6d& xi) {
  return detail::pseudo_solve(system.H, -system.b, length_scale_m, xi);
}

bool ResidualModel::update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                           const LinearSystem& system, const Correspondences&, const std::vector<double>&, int,
                           Eigen::Isometry3d& T_next) const {
  Vector6d xi;
  if (!solve_step(system, problem.length_scale_m(), xi)) return false;
  T_next = se3_exp(xi) * T_centred;
  return true;
}

Matrix6d ResidualModel::covariance(const LinearSystem& system, double length_scale_m) const {
  if (system.num_residuals <= 6) return Matrix6d::Zero();
  const double sigma_sq = 2.0 * system.cost / (system.num_residuals - 6.0);
  return sigma_sq * detail::pseudo_inverse(system.H, length_scale_m);
}

}  // namespace recal
