#pragma once
// Symmetric point-to-plane ICP (Rusinkiewicz 2019, "A Symmetric Objective Function for ICP"): minimises
// sum w ((R s - R^-1 q + t~) . (n_s + n_q))^2, rotating the source forward and the target back by half the motion
// each. Its linearisation (the paper's eq. (9)) is r = (s - q) . n + ((s + q) x n) . a~ + n . t~ with n = n_s + n_q,
// solved by Gauss-Newton for (a~, t~); the step is then applied as R(a, theta) T(t~ cos theta) R(a, theta) with
// theta = atan |a~| (the paper's sec. 3.2), which converges in fewer iterations than point-to-plane and widens its
// basin. Needs normals in both clouds (oriented consistently, e.g. towards the sensor).
// The loop's H and b use the common tangent xi = (2 a~, t~) (to first order the full motion's rotation and
// translation), so covariance and degeneracy read the same as for every other model.
// Thread-safety: one model per registration (residual_model.hpp): its const methods reuse scratch buffers.

#include <Eigen/Core>
#include <vector>

#include "recal/registration/engine/residual_model.hpp"

namespace recal {

/// The paper's residual with the summed normal n held fixed: p = T s (current pose),
/// r(a~, t~) = (R p - R^-1 q + t~ cos theta) . n with R = R(a~ / |a~|, atan |a~|);
/// J = dr/d(a~, t~) at 0 = [((p + q) x n)^T, n^T].
void symmetric_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& n_sum, double& r, Eigen::Matrix<double, 1, 6>& J);

/// The pose the paper's parameters (a~, t~) lead to from T: R(a, theta) T(t~ cos theta) R(a, theta) T.
Eigen::Isometry3d symmetric_step(const Vector6d& step, const Eigen::Isometry3d& T);

class SymmetricPointToPlaneModel final : public ResidualModel {
 public:
  std::string name() const override { return "symmetric"; }
  ProblemAttributes attributes() const override;
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;
  bool update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const LinearSystem& system,
              const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
              Eigen::Isometry3d& T_next) const override;

 private:
  mutable std::vector<double> partial_sums_;
};

}  // namespace recal
