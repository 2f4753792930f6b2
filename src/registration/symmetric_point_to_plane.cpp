#include "recal/registration/engine/symmetric_point_to_plane.hpp"

#include <cmath>

#include "pair_passes.hpp"

namespace recal {

void symmetric_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& n_sum, double& r, Eigen::Matrix<double, 1, 6>& J) {
  const Eigen::Vector3d p = T * s;
  r = (p - q).dot(n_sum);                           // Rusinkiewicz 2019, eq. (9) at a~ = t~ = 0
  J.head<3>() = (p + q).cross(n_sum).transpose();   // the source turns by +a~, the target by -a~
  J.tail<3>() = n_sum.transpose();
}

Eigen::Isometry3d symmetric_step(const Vector6d& step, const Eigen::Isometry3d& T) {
  // Rusinkiewicz 2019, sec. 3.2: a~ = a tan(theta), t~ = t / cos(theta); the motion is R T(t) R.
  const Eigen::Vector3d a_tilde = step.head<3>();
  const double tan_theta = a_tilde.norm();
  const double theta = std::atan(tan_theta);
  Eigen::Isometry3d half = Eigen::Isometry3d::Identity();
  if (tan_theta > 0) half.linear() = Eigen::AngleAxisd(theta, a_tilde / tan_theta).toRotationMatrix();
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = step.tail<3>() * std::cos(theta);
  return half * shift * half * T;
}

ProblemAttributes SymmetricPointToPlaneModel::attributes() const {
  ProblemAttributes a;
  a.source.normals = true;
  a.target.normals = true;
  return a;
}

void SymmetricPointToPlaneModel::residual_sizes(const RegistrationProblem& problem,
                                                const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                                                int num_threads, std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  const Eigen::Matrix3d R = T_centred.linear();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t j) {
    const Eigen::Vector3d n = R * source.normal(i) + target.normal(j);
    const double length = n.norm();
    return length > 1e-9 ? std::abs((T_centred * source.point(i) - target.point(j)).dot(n)) / length : 0.0;
  });
}

void SymmetricPointToPlaneModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                           const Correspondences& pairs, const std::vector<double>& weights,
                                           int num_threads, LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  const Eigen::Matrix3d R = T_centred.linear();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t j, double w, double* sums) {
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             const Eigen::Vector3d q = target.point(j);
                             const Eigen::Vector3d n = R * source.normal(i) + target.normal(j);
                             // In xi = (2 a~, t~), the full rotation, so H and b share every model's tangent.
                             const Eigen::Vector3d axis = 0.5 * (p + q).cross(n);
                             const double J[6] = {axis.x(), axis.y(), axis.z(), n.x(), n.y(), n.z()};
                             detail::add_scalar_residual(sums, J, (p - q).dot(n), w);
                           });
}

bool SymmetricPointToPlaneModel::update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                        const LinearSystem& system, const Correspondences&,
                                        const std::vector<double>&, int, Eigen::Isometry3d& T_next) const {
  Vector6d xi;
  if (!solve_step(system, problem.length_scale_m(), xi)) return false;
  Vector6d step;
  step << 0.5 * xi.head<3>(), xi.tail<3>();  // back to the paper's (a~, t~): each cloud turns by half
  T_next = symmetric_step(step, T_centred);
  return true;
}

}  // namespace recal
