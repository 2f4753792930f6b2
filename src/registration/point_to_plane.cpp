#include "recal/registration/engine/point_to_plane.hpp"

#include <cmath>

#include "kernel_scale.hpp"
#include "pair_passes.hpp"
#include "point_to_plane_kernel.hpp"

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

namespace {

using detail::KernelKind;

detail::PointToPlaneKernelInput kernel_input(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                             const Correspondences& pairs, const std::vector<double>& weights) {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::PointToPlaneKernelInput in{};
  in.sx = source.x.data(), in.sy = source.y.data(), in.sz = source.z.data();
  in.pair = pairs.target.data();
  in.target_planes = target.planes.data();
  in.zero_row = static_cast<std::uint32_t>(target.size());
  in.weights = weights.empty() ? nullptr : weights.data();
  in.kernel = KernelKind::kNone;
  const Eigen::Matrix3f R = T_centred.linear().cast<float>();
  const Eigen::Vector3f t = T_centred.translation().cast<float>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) in.R[3 * r + c] = R(r, c);
    in.t[r] = t(r);
  }
  return in;
}

// H, b and cost from the vectorised kernel, in fixed blocks added in block order.
void sum_blocks(const detail::PointToPlaneKernelInput& in, std::size_t n, int num_threads,
                std::vector<double>& partial_sums, LinearSystem& system) {
  double total[detail::kSystemWidth];
  detail::reduce_blocks(n, num_threads, detail::kSystemWidth, partial_sums, total,
                        [&](std::size_t begin, std::size_t end, double* sums) {
                          detail::point_to_plane_block(in, begin, end, sums);
                        });
  detail::to_linear_system(total, system);
}

}  // namespace

void PointToPlaneModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                       const Correspondences& pairs, int num_threads,
                                       std::vector<double>& sizes) const {
  // |n . p - d| from the float tangent-plane rows, as the linearisation kernel forms r.
  const detail::PointToPlaneKernelInput in = kernel_input(problem, T_centred, pairs, {});
  sizes.resize(pairs.size());
  detail::for_each_block(pairs.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    detail::point_to_plane_sizes(in, begin, end, sizes.data());
  });
}

void PointToPlaneModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                  const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                                  LinearSystem& system) const {
  // The fast path: a vectorised kernel over the float structure-of-arrays (point_to_plane_kernel.cpp), which
  // implements point_to_plane_residual() for every pair of a block at once.
  sum_blocks(kernel_input(problem, T_centred, pairs, weights), pairs.size(), num_threads, partial_sums_, system);
}

double PointToPlaneModel::linearise_reweighted(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                               const Correspondences& pairs, const RobustKernel* kernel,
                                               const KernelScale& scale, int num_threads,
                                               std::vector<double>& weights, LinearSystem& system) const {
  const KernelKind kind = detail::kind_of(kernel);
  if (kind == KernelKind::kNone || kind == KernelKind::kOther) {
    return ResidualModel::linearise_reweighted(problem, T_centred, pairs, kernel, scale, num_threads, weights, system);
  }
  // One pass: each block forms its residuals, their weights and its sums; the adaptive scale needs the residual
  // sizes of the sampled pairs only, by the same arithmetic as residual_sizes().
  detail::PointToPlaneKernelInput in = kernel_input(problem, T_centred, pairs, {});
  const double c = detail::kernel_scale(scale, pairs, scale_sample_, scale_sizes_,
                                        [&](const std::uint32_t* elements, std::size_t n, double* sizes) {
                                          detail::point_to_plane_sizes_at(in, elements, n, sizes);
                                        });
  weights.resize(pairs.size());
  in.kernel = kind;
  in.inverse_kernel_scale = 1.0 / c;
  in.kernel_weights = weights.data();
  sum_blocks(in, pairs.size(), num_threads, partial_sums_, system);
  return c;
}

}  // namespace recal
