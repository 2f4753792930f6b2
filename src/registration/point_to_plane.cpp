#include "recal/registration/point_to_plane.hpp"

#include <cmath>

#include "pair_passes.hpp"

namespace recal {

void point_to_plane_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             const Eigen::Vector3d& n, double& r, Eigen::Matrix<double, 1, 6>& J) {
  const Eigen::Vector3d p = T * s;
  r = (p - q).dot(n);  // Chen & Medioni 1991; the study's eq. (12)
  J.head<3>() = p.cross(n).transpose();  // n . (-[p]x w) = (p x n) . w
  J.tail<3>() = n.transpose();
}

ProblemAttributes PointToPlaneModel::attributes() const {
  ProblemAttributes a;
  a.target.normals = true;
  return a;
}

void PointToPlaneModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                       const Correspondences& pairs, int num_threads,
                                       std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t j) {
    return std::abs((T_centred * source.point(i) - target.point(j)).dot(target.normal(j)));
  });
}

void PointToPlaneModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                  const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                                  LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t j, double w, double* sums) {
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             const Eigen::Vector3d n = target.normal(j);
                             const Eigen::Vector3d pxn = p.cross(n);
                             const double J[6] = {pxn.x(), pxn.y(), pxn.z(), n.x(), n.y(), n.z()};
                             detail::add_scalar_residual(sums, J, (p - target.point(j)).dot(n), w);
                           });
}

}  // namespace recal
