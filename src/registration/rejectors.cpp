#include "recal/registration/engine/rejectors.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "block_reduction.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {

namespace {

// The matched squared distances, in source order.
void matched_distances(const Correspondences& pairs, std::vector<float>& out) {
  out.clear();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs.matched(i)) out.push_back(pairs.distance_sq[i]);
  }
}

void reject_beyond(float max_sq, Correspondences& pairs) {
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs.matched(i) && !(pairs.distance_sq[i] <= max_sq)) pairs.reject(i);
  }
}

}  // namespace

DistanceRejector::DistanceRejector(double max_distance_m) {
  if (!(max_distance_m > 0)) throw Error("distance rejector: the distance must be positive", ErrorKind::kUsage);
  max_distance_sq_ = static_cast<float>(max_distance_m * max_distance_m);
}

void DistanceRejector::reject(const Eigen::Isometry3d&, int, Correspondences& pairs) const {
  reject_beyond(max_distance_sq_, pairs);
}

MedianDistanceRejector::MedianDistanceRejector(double factor, double min_distance_m)
    : factor_(factor), min_distance_m_(min_distance_m) {
  if (!(factor > 0) || !(min_distance_m >= 0)) {
    throw Error("median distance rejector: the factor must be positive and the minimum distance not negative",
                ErrorKind::kUsage);
  }
}

void MedianDistanceRejector::reject(const Eigen::Isometry3d&, int, Correspondences& pairs) const {
  matched_distances(pairs, scratch_);
  if (scratch_.empty()) return;
  const auto middle = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
  std::nth_element(scratch_.begin(), middle, scratch_.end());
  const double gate = std::max(factor_ * std::sqrt(static_cast<double>(*middle)), min_distance_m_);
  reject_beyond(static_cast<float>(gate * gate), pairs);
}

OneToOneRejector::OneToOneRejector(std::size_t target_size)
    : best_(target_size, std::numeric_limits<std::uint64_t>::max()) {}

void OneToOneRejector::reject(const Eigen::Isometry3d&, int, Correspondences& pairs) const {
  // Non-negative floats order like their bit patterns, so one integer minimum picks the closest pair and, among
  // equal distances, the lowest source index.
  auto pack = [&](std::size_t i) {
    std::uint32_t bits;
    std::memcpy(&bits, &pairs.distance_sq[i], sizeof bits);
    return (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint64_t>(i);
  };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!pairs.matched(i)) continue;
    if (pairs.target[i] >= best_.size()) {
      throw Error("one-to-one rejector: target element " + std::to_string(pairs.target[i]) +
                      " outside the target size it was built for",
                  ErrorKind::kUsage);
    }
    std::uint64_t& best = best_[pairs.target[i]];
    best = std::min(best, pack(i));
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs.matched(i) && best_[pairs.target[i]] != pack(i)) pairs.reject(i);
  }
  // Reset only what was touched: every touched element kept exactly one pair, its winner.
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs.matched(i)) best_[pairs.target[i]] = std::numeric_limits<std::uint64_t>::max();
  }
}

NormalAngleRejector::NormalAngleRejector(const RegistrationProblem& problem, double max_angle_deg, bool unoriented)
    : problem_(problem), min_cos_(std::cos(deg_to_rad(max_angle_deg))), unoriented_(unoriented) {
  if (!(max_angle_deg > 0 && max_angle_deg <= 180)) {
    throw Error("normal angle rejector: the angle must be in (0, 180] degrees", ErrorKind::kUsage);
  }
  if (!problem.source().has_normals() || !problem.target().has_normals()) {
    throw Error("normal angle rejector: both clouds need normals", ErrorKind::kUsage);
  }
}

void NormalAngleRejector::reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const {
  const RegistrationCloud& source = problem_.source();
  const RegistrationCloud& target = problem_.target();
  const Eigen::Matrix3d R = T_centred.linear();
  detail::for_each_block(pairs.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!pairs.matched(i)) continue;
      const std::uint32_t j = pairs.target[i];
      const double c = (R * source.normal(i)).dot(target.normal(j));
      if ((unoriented_ ? std::abs(c) : c) < min_cos_) pairs.reject(i);
    }
  });
}

ViewRejector::ViewRejector(const RegistrationProblem& problem, const Intrinsics& intrinsics,
                           const Eigen::Isometry3d& T_camera_target)
    : problem_(problem), intrinsics_(intrinsics), T_camera_centred_(T_camera_target) {
  intrinsics_.validate("target view rejector");
  T_camera_centred_.translate(problem.target().centre);
}

void ViewRejector::reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const {
  const RegistrationCloud& source = problem_.source();
  const Eigen::Isometry3d T_camera_source = T_camera_centred_ * T_centred;
  detail::for_each_block(pairs.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!pairs.matched(i)) continue;
      const Eigen::Vector3d p = T_camera_source * source.point(i);
      if (!(p.z() > 0)) {
        pairs.reject(i);
        continue;
      }
      const Eigen::Vector2d pixel = intrinsics_.project(p);
      if (!intrinsics_.contains(pixel.x(), pixel.y())) pairs.reject(i);
    }
  });
}

TrimmedRejector::TrimmedRejector(double keep_fraction) : keep_fraction_(keep_fraction) {
  if (!(keep_fraction > 0 && keep_fraction <= 1)) {
    throw Error("trimmed rejector: the kept fraction must be in (0, 1]", ErrorKind::kUsage);
  }
}

void TrimmedRejector::reject(const Eigen::Isometry3d&, int, Correspondences& pairs) const {
  matched_distances(pairs, scratch_);
  const std::size_t n = scratch_.size();
  const std::size_t keep = static_cast<std::size_t>(std::ceil(keep_fraction_ * static_cast<double>(n)));
  if (keep >= n) return;
  std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(keep - 1), scratch_.end());
  const float limit = scratch_[keep - 1];
  // Strictly closer pairs all stay; pairs exactly at the limit stay in source order until `keep` are kept.
  std::size_t below = 0;
  for (float d : scratch_) below += d < limit;
  std::size_t at_limit_allowed = keep - below;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!pairs.matched(i)) continue;
    const float d = pairs.distance_sq[i];
    if (d < limit) continue;
    if (d == limit && at_limit_allowed > 0) {
      --at_limit_allowed;
      continue;
    }
    pairs.reject(i);
  }
}

}  // namespace recal
