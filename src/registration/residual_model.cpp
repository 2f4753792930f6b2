#include "recal/registration/engine/residual_model.hpp"

#include <Eigen/Eigenvalues>

#include "kernel_scale.hpp"
#include "tangent_solve.hpp"

namespace recal {

bool ResidualModel::solve_step(const LinearSystem& system, double length_scale_m, Vector6d& xi) {
  return detail::pseudo_solve(system.H, -system.b, length_scale_m, xi);
}

double ResidualModel::linearise_reweighted(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                           const Correspondences& pairs, const RobustKernel* kernel,
                                           const KernelScale& scale, int num_threads, std::vector<double>& weights,
                                           LinearSystem& system) const {
  if (kernel == nullptr) {
    weights.clear();  // no weights: every pair counts fully
    linearise(problem, T_centred, pairs, weights, num_threads, system);
    return 0.0;
  }
  residual_sizes(problem, T_centred, pairs, num_threads, sizes_);
  const double c = detail::kernel_scale(scale, pairs, sample_, sample_sizes_,
                                        [&](const std::uint32_t* elements, std::size_t n, double* sizes) {
                                          for (std::size_t k = 0; k < n; ++k) sizes[k] = sizes_[elements[k]];
                                        });
  weights.resize(sizes_.size());  // kept between iterations: no zero-fill of the whole array each time
  kernel->weights(sizes_.data(), sizes_.size(), c, weights.data());
  linearise(problem, T_centred, pairs, weights, num_threads, system);
  return c;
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
