#include "recal/core/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {

bool is_frame_name(const std::string& name) {
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (name.empty() || !letter(name.front()) || name.back() == '/') return false;
  for (std::size_t i = 1; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '/' ? name[i - 1] == '/' : !(letter(c) || digit(c))) return false;
  }
  return true;
}

bool Calibration::is_valid_depth(std::uint16_t raw) const {
  if (std::find(invalid_depth_values.begin(), invalid_depth_values.end(), raw) != invalid_depth_values.end()) {
    return false;
  }
  if (depth_range_m) {
    const double z = raw * depth_scale_m;
    return z >= depth_range_m->first && z <= depth_range_m->second;
  }
  return true;
}

void Calibration::validate(const std::string& context) const {
  camera.validate(context);
  if (!std::isfinite(depth_scale_m) || depth_scale_m <= 0) {
    throw Error(context, "depth_scale_m must be positive and finite");
  }
  if (depth_range_m) {
    const auto [near, far] = *depth_range_m;
    if (!std::isfinite(near) || !std::isfinite(far) || near < 0 || far <= near) {
      throw Error(context, "depth_range_m must be two finite values with 0 <= near < far");
    }
  }
  depth_noise.validate(context);
  if (!is_rigid(T_world_camera.matrix())) {
    throw Error(context, "T_world_camera is not a rigid transform (orthonormal rotation within 1e-6, last row 0 0 0 1)");
  }
  if (tolerance && !(std::isfinite(tolerance->translation_m) && tolerance->translation_m > 0 &&
                    std::isfinite(tolerance->rotation_deg) && tolerance->rotation_deg > 0)) {
    throw Error(context, "tolerance.translation_m and tolerance.rotation_deg must be positive and finite");
  }
  if (reference && !is_rigid(reference->T_world_camera.matrix())) {
    throw Error(context, "reference.T_world_camera is not a rigid transform (orthonormal rotation within 1e-6, last "
                         "row 0 0 0 1)");
  }
  if (reference && reference->frame_checksum.empty()) throw Error(context, "reference.frame_checksum is empty");
  if (recalibration && !is_rigid(recalibration->T_reference_current.matrix())) {
    throw Error(context, "recalibration.T_reference_current is not a rigid transform");
  }
  if (workspace_world && !workspace_world->valid()) {
    throw Error(context, "workspace_world must have finite min <= max on every axis");
  }
  for (const auto& [field, name] : {std::pair{"parent_frame", &parent_frame}, std::pair{"child_frame", &child_frame}}) {
    if (*name && !is_frame_name(**name)) {
      throw Error(context, std::string(field) + " must be a ROS frame name (letters, digits, '_', and '/' between "
                           "parts, starting with a letter or '_'), got \"" + **name + "\"");
    }
  }
  if (parent_frame_name() == child_frame_name()) {
    throw Error(context, "parent_frame and child_frame must differ (both are \"" + parent_frame_name() + "\")");
  }
}

}  // namespace recal
