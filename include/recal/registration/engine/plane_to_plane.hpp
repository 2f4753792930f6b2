#pragma once
// GICP / plane-to-plane ICP (Segal, Haehnel & Thrun 2009): each pair is a Mahalanobis residual d = T s - t with
// covariance C = C_t + R C_s R^T, minimising sum w d^T C^-1 d (Segal et al. eq. (2)). Both clouds' covariances are
// the regularised plane covariances of sec. III-B (from geometry/normals.hpp's estimate_covariances, or derived
// from normals by RegistrationCloud). C is re-formed with the current rotation each iteration and held fixed
// within it, as in the paper's optimisation. All arithmetic in double on centred coordinates.
// Thread-safety: one model per registration (residual_model.hpp): its const methods reuse scratch buffers.

#include <Eigen/Core>
#include <vector>

#include "recal/registration/engine/residual_model.hpp"

namespace recal {

/// M = (C_t + R C_s R^T)^-1 for the rotation of T; false when C is not positive definite.
bool plane_to_plane_information(const Eigen::Isometry3d& T, const Eigen::Matrix3d& C_source,
                                const Eigen::Matrix3d& C_target, Eigen::Matrix3d& M);

/// With M held fixed: r = L (T s - q) where L^T L = M, J = L [-[T s]x, I]. (The loop uses the equivalent
/// H += J_d^T M J_d, b += J_d^T M d with J_d = [-[T s]x, I].)
void plane_to_plane_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             const Eigen::Matrix3d& M, Eigen::Vector3d& r, Eigen::Matrix<double, 3, 6>& J);

class PlaneToPlaneModel final : public ResidualModel {
 public:
  std::string name() const override { return "gicp"; }
  ProblemAttributes attributes() const override;
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;

 private:
  mutable std::vector<double> partial_sums_;
};

}  // namespace recal
