#pragma once
// NICP / point-to-plane ICP (Chen & Medioni 1991; the study's eq. (12)): minimises sum w ((T s_i - t_i) . n_i)^2
// with n_i the target normal, so flat regions may slide along each other. Gauss-Newton steps.
//
// This is the fast path of recal: the per-point kernel reads float structure-of-arrays, forms the residual and
// Jacobian in registers and accumulates the 28 sums of H and b in double.
// Thread-safety: one model per registration (residual_model.hpp): its const methods reuse scratch buffers.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "recal/registration/engine/residual_model.hpp"

namespace recal {

/// r = (T s - q) . n and J = dr/dxi = [((T s) x n)^T, n^T] at xi = 0 for T <- exp(xi) T.
void point_to_plane_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             const Eigen::Vector3d& n, double& r, Eigen::Matrix<double, 1, 6>& J);

class PointToPlaneModel final : public ResidualModel {
 public:
  std::string name() const override { return "nicp"; }
  ProblemAttributes attributes() const override;
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;
  /// recal's kernels in one vectorised pass (weights formed with the residuals); other kernels as the default.
  double linearise_reweighted(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                              const Correspondences& pairs, const RobustKernel* kernel, const KernelScale& scale,
                              int num_threads, std::vector<double>& weights, LinearSystem& system) const override;

 private:
  mutable std::vector<double> partial_sums_;
  mutable std::vector<std::uint32_t> scale_sample_;
  mutable std::vector<double> scale_sizes_;
};

}  // namespace recal
