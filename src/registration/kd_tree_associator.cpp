#include "recal/registration/engine/kd_tree_associator.hpp"

#include <algorithm>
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
  const RegistrationCloud& source = problem.source();
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (source.usable(i)) {
      source_radius_m_ = std::max(source_radius_m_, Eigen::Vector3f(source.x[i], source.y[i], source.z[i]).norm());
    }
  }
}

KdTreeAssociator::~KdTreeAssociator() = default;

void KdTreeAssociator::associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const {
  const RegistrationCloud& source = problem_.source();
  const RegistrationCloud& target = problem_.target();
  out.resize(source.size());
  if (memory_.size() != source.size()) memory_.assign(source.size(), Memory{});
  const bool limited = options_.max_distance_m > 0 && std::isfinite(options_.max_distance_m);
  const float max_sq = limited ? static_cast<float>(options_.max_distance_m * options_.max_distance_m)
                               : std::numeric_limits<float>::infinity();
  const Eigen::Matrix3f R = T_centred.linear().cast<float>();
  const Eigen::Vector3f t = T_centred.translation().cast<float>();
  const Eigen::Isometry3d T_inverse = T_centred.inverse();
  const Eigen::Matrix3f Ri = T_inverse.linear().cast<float>();
  const Eigen::Vector3f ti = T_inverse.translation().cast<float>();
  // Float rounding of the centred positions and distances is ~1e-7 m; the margin keeps the reuse test far from it,
  // so a reused partner is the one a search would return (up to exact ties).
  constexpr float kMargin_m = 2e-6f;
  // Below this move of any source element since the previous call, searches also find the runner-up, so that the
  // next calls can reuse them: the reuse test needs 2 x move < d2 - d1, and d2 - d1 is a fraction of the target's
  // point spacing (millimetres for depth frames).
  constexpr double kRememberBelow_m = 2.5e-4;
  bool remember = false;
  if (last_T_) {
    const Eigen::Isometry3d delta = T_centred * last_T_->inverse();
    const double moved_bound_m = delta.translation().norm() + Eigen::AngleAxisd(delta.linear()).angle() * source_radius_m_;
    remember = moved_bound_m < kRememberBelow_m;
  }
  last_T_ = T_centred;
  // Every element is handled on its own (its memory included), so the thread count changes no result.
  detail::for_each_block(source.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!source.usable(i)) {  // no position: never matched
        out.target[i] = kNoMatch;
        out.distance_sq[i] = 0;
        continue;
      }
      const Eigen::Vector3f p = R * Eigen::Vector3f(source.x[i], source.y[i], source.z[i]) + t;
      Memory& memory = memory_[i];
      Neighbor nearest;
      bool found = false;
      bool still_nearest = false;
      if (memory.target != kNoMatch) {
        const float moved = (p - Eigen::Vector3f(memory.x, memory.y, memory.z)).norm();
        still_nearest = memory.d1 + moved + kMargin_m < memory.d2 - moved;
      }
      if (still_nearest) {
        // Inside the gate or not decides the match, as a search would.
        const std::uint32_t j = memory.target;
        const float dx = p.x() - target.x[j], dy = p.y() - target.y[j], dz = p.z() - target.z[j];
        nearest = {j, dx * dx + dy * dy + dz * dz};
        found = nearest.distance_sq <= max_sq;
      } else if (remember) {
        float second_sq = max_sq;
        found = target_tree_.nearest_two(p, nearest, second_sq, max_sq);
        memory = found ? Memory{p.x(), p.y(), p.z(), nearest.index, std::sqrt(nearest.distance_sq), std::sqrt(second_sq)}
                       : Memory{};
      } else {
        found = target_tree_.nearest(p, nearest, max_sq);
        memory.target = kNoMatch;
      }
      if (found && options_.mutual) {
        // Reciprocal check in source coordinates, so the source tree never needs rebuilding.
        const std::uint32_t j = nearest.index;
        const Eigen::Vector3f q = Ri * Eigen::Vector3f(target.x[j], target.y[j], target.z[j]) + ti;
        Neighbor back;
        found = source_tree_.nearest(q, back) && back.index == i;
      }
      out.target[i] = found ? nearest.index : kNoMatch;
      out.distance_sq[i] = found ? nearest.distance_sq : 0;
    }
  });
}

}  // namespace recal
