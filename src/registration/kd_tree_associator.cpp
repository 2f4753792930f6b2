#include "recal/registration/kd_tree_associator.hpp"

#include <cmath>
#include <limits>

#include "block_reduction.hpp"

namespace recal {

namespace {

std::vector<Eigen::Vector3f> positions(const RegistrationCloud& cloud) {
  std::vector<Eigen::Vector3f> p(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) p[i] = {cloud.x[i], cloud.y[i], cloud.z[i]};  // NaN: not indexed
  return p;
}

}  // namespace

KdTreeAssociator::KdTreeAssociator(const RegistrationProblem& problem, const KdTreeAssociationOptions& options)
    : problem_(problem), options_(options), target_tree_(positions(problem.target())) {
  if (options_.mutual) source_tree_ = KdTree(positions(problem.source()));
}

KdTreeAssociator::~KdTreeAssociator() = default;

void KdTreeAssociator::associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const {
  const RegistrationCloud& source = problem_.source();
  const RegistrationCloud& target = problem_.target();
  out.resize(source.size());
  const bool limited = options_.max_distance_m > 0 && std::isfinite(options_.max_distance_m);
  const float max_sq = limited ? static_cast<float>(options_.max_distance_m * options_.max_distance_m)
                               : std::numeric_limits<float>::infinity();
  const Eigen::Matrix3f R = T_centred.linear().cast<float>();
  const Eigen::Vector3f t = T_centred.translation().cast<float>();
  const Eigen::Isometry3d T_inverse = T_centred.inverse();
  const Eigen::Matrix3f Ri = T_inverse.linear().cast<float>();
  const Eigen::Vector3f ti = T_inverse.translation().cast<float>();
  detail::for_each_block(source.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f p = R * Eigen::Vector3f(source.x[i], source.y[i], source.z[i]) + t;
      Neighbor nearest;
      if (!target_tree_.nearest(p, nearest, max_sq)) {
        out.target[i] = kNoMatch;
        out.distance_sq[i] = 0;
        continue;
      }
      if (options_.mutual) {
        // Reciprocal check in source coordinates, so the source tree never needs rebuilding.
        const std::uint32_t j = nearest.index;
        const Eigen::Vector3f q = Ri * Eigen::Vector3f(target.x[j], target.y[j], target.z[j]) + ti;
        Neighbor back;
        if (!source_tree_.nearest(q, back) || back.index != i) {
          out.target[i] = kNoMatch;
          out.distance_sq[i] = 0;
          continue;
        }
      }
      out.target[i] = nearest.index;
      out.distance_sq[i] = nearest.distance_sq;
    }
  });
}

}  // namespace recal
