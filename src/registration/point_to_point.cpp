#include "recal/registration/engine/point_to_point.hpp"

#include <cmath>

#include "pair_passes.hpp"

namespace recal {

void point_to_point_residual(const Eigen::Isometry3d& T, const Eigen::Vector3d& s, const Eigen::Vector3d& q,
                             Eigen::Vector3d& r, Eigen::Matrix<double, 3, 6>& J) {
  const Eigen::Vector3d p = T * s;
  r = p - q;
  J.leftCols<3>() = -skew(p);  // d(exp(w) p)/dw = -[p]x
  J.rightCols<3>().setIdentity();
}

void PointToPointModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                       const Correspondences& pairs, int num_threads,
                                       std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t j) {
    return (T_centred * source.point(i) - target.point(j)).norm();
  });
}

void PointToPointModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                  const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                                  LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t j, double w, double* sums) {
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             detail::add_point_residual(sums, p, p - target.point(j), w * Eigen::Matrix3d::Identity());
                           });
}

bool PointToPointModel::update(const RegistrationProblem& problem, const Eigen::Isometry3d&, const LinearSystem&,
                               const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                               Eigen::Isometry3d& T_next) const {
  const RegistrationCloud& source = problem.source();
  const RegistrationCloud& target = problem.target();
  const std::size_t blocks = detail::block_count(pairs.size());
  partial_alignments_.assign(blocks, UmeyamaAccumulator());
  detail::for_each_block(pairs.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    UmeyamaAccumulator& accumulator = partial_alignments_[begin / detail::kBlockSize];
    for (std::size_t i = begin; i < end; ++i) {
      if (!pairs.matched(i)) continue;
      const double w = weights.empty() ? 1.0 : weights[i];
      if (w > 0) accumulator.add(source.point(i), target.point(pairs.target[i]), w);
    }
  });
  UmeyamaAccumulator all;
  for (const UmeyamaAccumulator& partial : partial_alignments_) all.merge(partial);  // block order: deterministic
  return all.solve(T_next);
}

}  // namespace recal
