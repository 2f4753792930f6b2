#pragma once
// The calibration in the formats robotics stacks read (recal export, recalibrate --export): a ROS 2 launch file
// with tf2's static_transform_publisher, a URDF fixed joint, an easy_handeye calibration (YAML), plain JSON. Each
// states the direction: parent -> child, the pose of the child frame (the camera) in the parent frame (the world),
// which is the calibration's T_world_camera and tf2's convention (the transform maps child coordinates into the
// parent frame).

#include <filesystem>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"

namespace recal::cli {

enum class ExportFormat { kTf2Static, kUrdf, kEasyHandeye, kJson };

/// "tf2-static", "urdf", "easy-handeye", "json".
std::vector<std::string> export_format_names();
/// Inverse of the names above; throws recal::Error (usage) for others.
ExportFormat parse_export_format(const std::string& name);

/// `calibration`'s T_world_camera from its parent_frame to its child_frame as `format` text; `source` (the
/// calibration file) is named in the output.
std::string export_calibration(const Calibration& calibration, ExportFormat format, const std::string& source);

/// Where recalibrate --export writes beside `calibration_file`: the same name with calibration.json's ".json"
/// replaced by ".launch.py", ".urdf", ".easy_handeye.yaml" or ".transform.json".
std::filesystem::path export_path(const std::filesystem::path& calibration_file, ExportFormat format);

/// Roll, pitch, yaw [rad] of R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis rpy), exact to rounding at every
/// pitch, gimbal lock included (R is rebuilt from them to ~1e-16).
Eigen::Vector3d fixed_axis_rpy(const Eigen::Matrix3d& R);

}  // namespace recal::cli
