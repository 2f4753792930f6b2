#pragma once
// ICP point-to-point (Besl & McKay 1992): minimises sum w |T s_i - t_i|^2 over the current pairs. The update is the
// closed-form weighted least-squares alignment of the pairs (Umeyama 1991, as Besl & McKay use Horn's quaternion
// method), so one iteration solves its subproblem exactly; H and b are still formed for the covariance and the
// degeneracy report.
// Thread-safety: one model per registration (residual_model.hpp): its const methods reuse scratch buffers.

#include <Eigen/Core>
#include <vector>

#include "recal/registration/engine/residual_model.hpp"
#include "recal/registration/umeyama.hpp"

namespace recal {

/// r = T s - q and J = dr/dxi at xi = 0 for T <- exp(xi) T: J = [-[T s]x, I].
void point_to_point_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             Eigen::Vector3d& r, Eigen::Matrix<double, 3, 6>& J);

class PointToPointModel final : public ResidualModel {
 public:
  std::string name() const override { return "icp"; }
  ProblemAttributes attributes() const override { return {}; }
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;
  /// Besl & McKay's step: the weighted Umeyama alignment of (s_i, t_i) replaces the estimate.
  bool update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const LinearSystem& system,
              const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
              Eigen::Isometry3d& T_next) const override;

 private:
  mutable std::vector<double> partial_sums_;
  mutable std::vector<UmeyamaAccumulator> partial_alignments_;
};

}  // namespace recal
