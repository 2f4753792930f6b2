#include "recal/core/pose.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  // Eigen's AngleAxis conversion goes through a quaternion, which is well conditioned at 0 and at pi.
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > kPi) {
    angle = 2 * kPi - angle;
    axis = -axis;
  }
  return axis * angle;
}

namespace {

// Left Jacobian of SO(3): V(w) = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2.
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d W = skew(w);
  if (t < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / (t * t) * W + (t - std::sin(t)) / (t * t * t) * W * W;
}

}  // namespace

Eigen::Isometry3d se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d w = xi.head<3>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3_exp(w);
  T.translation() = so3_left_jacobian(w) * xi.tail<3>();
  return T;
}

Vector6d se3_log(const Eigen::Isometry3d& T) {
  Vector6d xi;
  const Eigen::Vector3d w = so3_log(T.linear());
  xi.head<3>() = w;
  xi.tail<3>() = so3_left_jacobian(w).inverse() * T.translation();
  return xi;
}

double rotation_angle_rad(const Eigen::Isometry3d& T) {
  // atan2 of |sin| and cos from the quaternion is accurate at small angles, where acos((trace - 1) / 2) is not.
  const Eigen::Quaterniond q(T.linear());
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double rotation_distance_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();
  relative.linear() = a.linear().transpose() * b.linear();
  return rotation_angle_rad(relative);
}

double translation_distance_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

bool is_rigid(const Eigen::Matrix4d& M, double tolerance) {
  if (!M.allFinite()) return false;
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (((R.transpose() * R) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tolerance) return false;
  if (std::abs(R.determinant() - 1.0) > tolerance) return false;
  const Eigen::RowVector4d last = M.row(3);
  return (last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= tolerance;
}

Eigen::Isometry3d to_pose_checked(const Eigen::Matrix4d& M, const std::string& context, double tolerance) {
  if (!M.allFinite()) throw Error(context, "matrix has a NaN or infinite entry");
  if (!is_rigid(M, tolerance)) {
    throw Error(context, "matrix is not a rigid transform (rotation must be orthonormal with det +1 within " +
                             std::to_string(tolerance) + ", last row 0 0 0 1)");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Isometry3d make_pose(const Eigen::Vector3d& axis, double angle_rad, const Eigen::Vector3d& translation_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (axis.norm() > 0) T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = translation_m;
  return T;
}

Eigen::Isometry3d make_pose_rpy(double roll_rad, double pitch_rad, double yaw_rad,
                                const Eigen::Vector3d& translation_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = translation_m;
  return T;
}

}  // namespace recal
