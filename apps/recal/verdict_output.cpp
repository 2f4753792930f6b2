#include "verdict_output.hpp"

#include <algorithm>
#include <cmath>

#include "recal/core/pose.hpp"
#include "recal/pipeline/result_json.hpp"
#include "recal/pipeline/verdict_advice.hpp"
#include "text_format.hpp"

namespace recal::cli {

Eigen::Vector3d roll_pitch_yaw_deg(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll = 0, yaw = 0;
  if (std::abs(R(2, 0)) < 1 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return Eigen::Vector3d(rad_to_deg(roll), rad_to_deg(pitch), rad_to_deg(yaw));
}

std::string verdict_line(const RecalibrationResult& r) {
  return r.accepted ? "ACCEPTED: " + r.explanation : "REJECTED (" + to_string(r.reason) + "): " + r.explanation;
}

std::string pose_lines(const Eigen::Isometry3d& T, const std::string& indent) {
  const Eigen::AngleAxisd axis_angle(T.linear());
  const Eigen::Vector3d axis = axis_angle.angle() > 0 ? axis_angle.axis() : Eigen::Vector3d::UnitZ();
  std::string text = indent + "translation " + vector_text(T.translation(), 4) + " m\n";
  const Eigen::Vector3d rpy = roll_pitch_yaw_deg(T.linear());
  text += indent + "roll " + fixed(rpy.x(), 3) + ", pitch " + fixed(rpy.y(), 3) + ", yaw " + fixed(rpy.z(), 3) +
          " deg (" + fixed(rad_to_deg(axis_angle.angle()), 3) + " deg about " + vector_text(axis, 4) + ")\n";
  for (int r = 0; r < 4; ++r) {
    text += indent + "[";
    for (int c = 0; c < 4; ++c) {
      const std::string value = fixed(T.matrix()(r, c), 6);
      text += (c ? " " : "") + std::string(value.size() < 10 ? 10 - value.size() : 0, ' ') + value;
    }
    text += "]\n";
  }
  return text;
}

nlohmann::json result_json(const RecalibrationResult& r) {
  nlohmann::json j = to_json(r);
  j["next_step"] = r.accepted ? nlohmann::json() : nlohmann::json(next_step(r.reason));
  return j;
}

}  // namespace recal::cli
