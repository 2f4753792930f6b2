#pragma once
// Rigid motions of a body in the work cell (a bumped camera, a pushed bench, a knocked object), written the way a
// person describes them: a translation along the world axes and a rotation about the body's own origin.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace recal::sim {

struct Motion {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  ///< along the world (bench) axes [m]
  /// Rotation vector (axis * angle) in world axes [rad], about the moving body's origin (camera centre, bench
  /// centre, object base).
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();

  bool is_identity() const { return translation_m.isZero() && rotation_rad.isZero(); }
  /// The body's new pose: R' = exp(rotation) R, t' = t + translation.
  Eigen::Isometry3d apply(const Eigen::Isometry3d& T_frame_body) const;
  double translation_norm_m() const { return translation_m.norm(); }
  double angle_rad() const { return rotation_rad.norm(); }
  /// {"translation_m": [..], "rotation_deg": [..], "angle_deg": .., "distance_m": ..}
  nlohmann::json to_json() const;
};

/// Parses "tx=0.05,ty=-0.1,rz_deg=5": keys tx ty tz [m] and rx_deg ry_deg rz_deg (rotation-vector components in
/// degrees); also "random:T,R" for a seeded random motion of exactly T metres and R degrees in uniformly random
/// directions. Throws recal::Error (kBadInput) naming `context` for anything else.
Motion parse_motion(const std::string& text, std::uint64_t seed, const std::string& context);

/// A motion of exactly `distance_m` along a random direction and `angle_rad` about a random axis (both uniform on
/// the sphere), from `seed`.
Motion random_motion(double distance_m, double angle_rad, std::uint64_t seed);

/// Magnitude ranges of a knock to a body (a bumped camera mount): translation [m], rotation [rad].
struct BumpRange {
  double min_distance_m = 0.0;
  double max_distance_m = 0.05;
  double min_angle_rad = 0.0;
  double max_angle_rad = 0.05235987755982989;  ///< 3 degrees
};

/// A random bump from `seed`: a translation whose length is uniform in [min_distance_m, max_distance_m] and a
/// rotation about the body's origin by an angle uniform in [min_angle_rad, max_angle_rad], directions uniform on the
/// sphere (random_motion with drawn magnitudes). Throws recal::Error (kUsage) for a negative or reversed range.
Motion random_bump(const BumpRange& range, std::uint64_t seed);

}  // namespace recal::sim
