#pragma once
// Rigid transforms on Eigen::Isometry3d.
//
// Naming: T_a_b maps coordinates of frame b into frame a, p_a = T_a_b * p_b; T_a_c = T_a_b * T_b_c.
// Tangent vectors are ordered [rotation (rad); translation (m)] everywhere in recal: xi = (wx, wy, wz, vx, vy, vz).
// Units: metres and radians; degrees appear only in names that end in _deg.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace recal {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// [w]x such that skew(w) * v = w x v.
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

/// Rodrigues' formula: rotation by |w| rad about w / |w|.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);
/// Rotation vector of R (angle in [0, pi]); stable near 0 and pi.
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);

/// Exponential map of se(3): xi = [w; v] -> [exp(w) | V(w) v] with V the left Jacobian of SO(3).
Eigen::Isometry3d se3_exp(const Vector6d& xi);
/// Inverse of se3_exp.
Vector6d se3_log(const Eigen::Isometry3d& T);

/// Angle [rad] of the rotation of T.
double rotation_angle_rad(const Eigen::Isometry3d& T);
/// Angle [rad] of the relative rotation between a and b (geodesic distance on SO(3)).
double rotation_distance_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
/// Distance [m] between the translations of a and b.
double translation_distance_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// True when the top-left 3x3 is a rotation within `tolerance` (R^T R = I, det R = +1, elementwise) and the last
/// row is exactly 0 0 0 1 (within `tolerance`); every entry must be finite.
bool is_rigid(const Eigen::Matrix4d& M, double tolerance = 1e-6);

/// Converts a 4x4 matrix into a pose, throwing recal::Error naming `context` (a file and field) unless is_rigid.
Eigen::Isometry3d to_pose_checked(const Eigen::Matrix4d& M, const std::string& context, double tolerance = 1e-6);

/// The closest rotation (Frobenius norm, via SVD) to a nearly orthonormal matrix; for imported poses that were
/// written with few digits.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

/// Pose from a rotation about `axis` (need not be unit) by `angle_rad`, followed by `translation_m`.
Eigen::Isometry3d make_pose(const Eigen::Vector3d& axis, double angle_rad, const Eigen::Vector3d& translation_m);
/// Pose from roll (x), pitch (y), yaw (z) [rad], R = Rz(yaw) Ry(pitch) Rx(roll), and a translation [m].
Eigen::Isometry3d make_pose_rpy(double roll_rad, double pitch_rad, double yaw_rad,
                                const Eigen::Vector3d& translation_m);

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace recal
