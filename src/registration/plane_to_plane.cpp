#include "recal/registration/engine/plane_to_plane.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "pair_passes.hpp"

namespace recal {

bool plane_to_plane_information(const Eigen::Isometry3d& T, const Eigen::Matrix3d& C_source,
                                const Eigen::Matrix3d& C_target, Eigen::Matrix3d& M) {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Matrix3d C = C_target + R * C_source * R.transpose();  // Segal et al. 2009, eq. (2)
  const double det = C.determinant();
  if (!(det > 0) || !std::isfinite(det)) return false;
  M = C.inverse();
  return M.allFinite();
}

void plane_to_plane_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             const Eigen::Matrix3d& M, Eigen::Vector3d& r, Eigen::Matrix<double, 3, 6>& J) {
  const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(M).matrixU();  // L^T L = M
  const Eigen::Vector3d p = T * s;
  r = L * (p - q);
  Eigen::Matrix<double, 3, 6> J_d;
  J_d.leftCols<3>() = -skew(p);
  J_d.rightCols<3>().setIdentity();
  J = L * J_d;
}

ProblemAttributes PlaneToPlaneModel::attributes() const {
  ProblemAttributes a;
  a.source.covariances = true;
  a.target.covariances = true;
  return a;
}

void PlaneToPlaneModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                       const Correspondences& pairs, int num_threads,
                                       std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t j) {
    Eigen::Matrix3d M;
    if (!plane_to_plane_information(T_centred, source.covariance(i), target.covariance(j), M)) return 0.0;
    const Eigen::Vector3d d = T_centred * source.point(i) - target.point(j);
    return std::sqrt(std::max(0.0, d.dot(M * d)));
  });
}

void PlaneToPlaneModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                  const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                                  LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t j, double w, double* sums) {
                             Eigen::Matrix3d M;
                             if (!plane_to_plane_information(T_centred, source.covariance(i), target.covariance(j), M)) {
                               return;
                             }
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             detail::add_point_residual(sums, p, p - target.point(j), w * M);
                           });
}

}  // namespace recal
