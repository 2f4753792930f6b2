#include "recal/registration/engine/registration_problem.hpp"

#include <cmath>

namespace recal {

namespace {

// Mean of the valid, finite points, in double.
Eigen::Vector3d mean_position(const PointCloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i) || !cloud.points[i].allFinite()) continue;
    sum += cloud.points[i].cast<double>();
    ++n;
  }
  return n > 0 ? Eigen::Vector3d(sum / static_cast<double>(n)) : Eigen::Vector3d::Zero();
}

Eigen::Isometry3d translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

}  // namespace

RegistrationProblem::RegistrationProblem(const PointCloud& source, const PointCloud& target,
                                         const ProblemAttributes& attributes)
    : RegistrationProblem(source, make_target(target, attributes), attributes) {}

RegistrationProblem::RegistrationProblem(const PointCloud& source, std::shared_ptr<const RegistrationCloud> target,
                                         const ProblemAttributes& attributes)
    : source_(source, mean_position(source), attributes.source, RegistrationCloud::Layout::kCompact, "source cloud",
              attributes.plane_epsilon),
      target_(std::move(target)) {
  double sum_sq = 0;
  for (std::size_t i = 0; i < source_.size(); ++i) sum_sq += source_.point(i).squaredNorm();
  const double rms = source_.size() > 0 ? std::sqrt(sum_sq / static_cast<double>(source_.size())) : 0.0;
  length_scale_m_ = std::max(rms, 1e-3);
}

std::shared_ptr<const RegistrationCloud> RegistrationProblem::make_target(const PointCloud& target,
                                                                          const ProblemAttributes& attributes) {
  return std::make_shared<const RegistrationCloud>(
      target, mean_position(target), attributes.target,
      attributes.target_grid ? RegistrationCloud::Layout::kGrid : RegistrationCloud::Layout::kCompact, "target cloud",
      attributes.plane_epsilon);
}

Eigen::Isometry3d RegistrationProblem::to_centred(const Eigen::Isometry3d& T_target_source) const {
  return translation(-target_->centre) * T_target_source * translation(source_.centre);
}

Eigen::Isometry3d RegistrationProblem::from_centred(const Eigen::Isometry3d& T_centred) const {
  return translation(target_->centre) * T_centred * translation(-source_.centre);
}

Matrix6d RegistrationProblem::centred_to_target_tangent() const {
  Matrix6d A = Matrix6d::Identity();
  A.bottomLeftCorner<3, 3>() = skew(target_->centre);
  return A;
}

}  // namespace recal
