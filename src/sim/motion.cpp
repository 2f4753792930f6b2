#include "recal/sim/motion.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/random.hpp"

namespace recal::sim {

Eigen::Isometry3d Motion::apply(const Eigen::Isometry3d& T_frame_body) const {
  Eigen::Isometry3d T = T_frame_body;
  T.linear() = so3_exp(rotation_rad) * T_frame_body.linear();
  T.translation() = T_frame_body.translation() + translation_m;
  return T;
}

nlohmann::json Motion::to_json() const {
  const Eigen::Vector3d deg = rotation_rad * (180.0 / kPi);
  return {{"translation_m", {translation_m.x(), translation_m.y(), translation_m.z()}},
          {"rotation_deg", {deg.x(), deg.y(), deg.z()}},
          {"distance_m", translation_norm_m()},
          {"angle_deg", rad_to_deg(angle_rad())}};
}

Motion random_motion(double distance_m, double angle_rad, std::uint64_t seed) {
  RandomStream r(hash_keys(seed, 0x307104ULL));
  auto direction = [&r] {
    // Uniform on the sphere: normalised isotropic Gaussian.
    for (;;) {
      double a, b, c, d;
      r.gaussian_pair(a, b);
      r.gaussian_pair(c, d);
      const Eigen::Vector3d v(a, b, c);
      if (v.norm() > 1e-6) return Eigen::Vector3d(v.normalized());
    }
  };
  Motion m;
  m.translation_m = distance_m * direction();
  m.rotation_rad = angle_rad * direction();
  return m;
}

Motion random_bump(const BumpRange& range, std::uint64_t seed) {
  const bool ordered = range.min_distance_m >= 0.0 && range.min_distance_m <= range.max_distance_m &&
                       range.min_angle_rad >= 0.0 && range.min_angle_rad <= range.max_angle_rad;
  if (!ordered || !std::isfinite(range.max_distance_m) || !std::isfinite(range.max_angle_rad)) {
    throw Error("bump range must have 0 <= min <= max for distance and angle (got " +
                    std::to_string(range.min_distance_m) + "-" + std::to_string(range.max_distance_m) + " m, " +
                    std::to_string(range.min_angle_rad) + "-" + std::to_string(range.max_angle_rad) + " rad)",
                ErrorKind::kUsage);
  }
  // Magnitudes from a stream of their own: the directions are random_motion's for the same seed.
  RandomStream r(hash_keys(seed, 0xb0e4bULL));
  const double distance = r.uniform(range.min_distance_m, range.max_distance_m);
  const double angle = r.uniform(range.min_angle_rad, range.max_angle_rad);
  return random_motion(distance, angle, seed);
}

Motion parse_motion(const std::string& text, std::uint64_t seed, const std::string& context) {
  auto fail = [&](const std::string& what) {
    throw Error(context, "motion '" + text + "' " + what +
                             " (expected e.g. \"tx=0.05,ty=0.1,rz_deg=5\" or \"random:0.2,10\")");
  };
  auto to_number = [&](const std::string& s) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(s, &used);
    } catch (const std::exception&) {
      fail("has a value that is not a number: '" + s + "'");
    }
    if (used != s.size() || !std::isfinite(x)) fail("has a value that is not a number: '" + s + "'");
    return x;
  };
  if (text.rfind("random", 0) == 0) {
    double distance = 0.1, angle_deg = 5.0;
    if (text.size() > 6) {
      if (text[6] != ':') fail("is not understood");
      const std::string args = text.substr(7);
      const std::size_t comma = args.find(',');
      if (comma == std::string::npos) fail("needs two values after random: (metres, degrees)");
      distance = to_number(args.substr(0, comma));
      angle_deg = to_number(args.substr(comma + 1));
    }
    if (distance < 0 || angle_deg < 0) fail("needs non-negative magnitudes");
    return random_motion(distance, deg_to_rad(angle_deg), seed);
  }
  Motion m;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) fail("has an item without '=': '" + item + "'");
    const std::string key = item.substr(0, eq);
    const double value = to_number(item.substr(eq + 1));
    if (key == "tx") {
      m.translation_m.x() = value;
    } else if (key == "ty") {
      m.translation_m.y() = value;
    } else if (key == "tz") {
      m.translation_m.z() = value;
    } else if (key == "rx_deg") {
      m.rotation_rad.x() = deg_to_rad(value);
    } else if (key == "ry_deg") {
      m.rotation_rad.y() = deg_to_rad(value);
    } else if (key == "rz_deg") {
      m.rotation_rad.z() = deg_to_rad(value);
    } else {
      fail("has an unknown key '" + key + "' (keys: tx ty tz [m], rx_deg ry_deg rz_deg [deg])");
    }
  }
  return m;
}

}  // namespace recal::sim
