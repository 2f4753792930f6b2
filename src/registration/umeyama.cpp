#include "recal/registration/umeyama.hpp"

#include <Eigen/SVD>

namespace recal {

void UmeyamaAccumulator::add(const Eigen::Vector3d& source, const Eigen::Vector3d& target, double weight) {
  if (!(weight > 0)) return;
  if (!has_reference_) {
    has_reference_ = true;
    reference_source_ = source;
    reference_target_ = target;
  }
  const Eigen::Vector3d s = source - reference_source_, t = target - reference_target_;
  weight_sum_ += weight;
  sum_source_ += weight * s;
  sum_target_ += weight * t;
  sum_target_source_ += weight * t * s.transpose();
  ++count_;
}

void UmeyamaAccumulator::merge(const UmeyamaAccumulator& other) {
  if (other.count_ == 0) return;
  if (!has_reference_) {
    *this = other;
    return;
  }
  // Re-express the other's sums relative to this reference: s' = s + d_s, t' = t + d_t.
  const Eigen::Vector3d ds = other.reference_source_ - reference_source_;
  const Eigen::Vector3d dt = other.reference_target_ - reference_target_;
  const double w = other.weight_sum_;
  sum_target_source_ += other.sum_target_source_ + other.sum_target_ * ds.transpose() +
                        dt * other.sum_source_.transpose() + w * dt * ds.transpose();
  sum_source_ += other.sum_source_ + w * ds;
  sum_target_ += other.sum_target_ + w * dt;
  weight_sum_ += w;
  count_ += other.count_;
}

bool UmeyamaAccumulator::solve(Eigen::Isometry3d& T_target_source) const {
  if (count_ < 3 || !(weight_sum_ > 0)) return false;
  const Eigen::Vector3d mean_s = sum_source_ / weight_sum_;
  const Eigen::Vector3d mean_t = sum_target_ / weight_sum_;
  // Umeyama 1991, eq. (38): Sigma = 1/n sum (t - mu_t)(s - mu_s)^T.
  const Eigen::Matrix3d sigma = sum_target_source_ / weight_sum_ - mean_t * mean_s.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular = svd.singularValues();
  // Collinear or coincident pairs leave the rotation about their line undetermined.
  if (!(singular(1) > 1e-12 * std::max(1.0, singular(0)))) return false;
  // Eq. (39)-(40): S = diag(1, 1, det(U V^T)) guards against reflections.
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * S * svd.matrixV().transpose();
  T_target_source = Eigen::Isometry3d::Identity();
  T_target_source.linear() = R;
  T_target_source.translation() = (reference_target_ + mean_t) - R * (reference_source_ + mean_s);
  return true;
}

bool umeyama(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
             const std::vector<double>& weights, Eigen::Isometry3d& T_target_source) {
  if (source.size() != target.size() || (!weights.empty() && weights.size() != source.size())) return false;
  UmeyamaAccumulator accumulator;
  for (std::size_t i = 0; i < source.size(); ++i) {
    accumulator.add(source[i], target[i], weights.empty() ? 1.0 : weights[i]);
  }
  return accumulator.solve(T_target_source);
}

}  // namespace recal
