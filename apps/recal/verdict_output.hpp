#pragma once
// How recalibrate and monitor show a result: the verdict a person reads first, then either the new pose or what
// to do next; the JSON form with the next step.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "recal/pipeline/recalibrator.hpp"

namespace recal::cli {

/// Roll, pitch, yaw [deg] of R = Rz(yaw) Ry(pitch) Rx(roll), the convention of `recal calibration set`; at
/// pitch +-90 deg (gimbal lock) roll is 0 and yaw takes the whole turn about the vertical.
Eigen::Vector3d roll_pitch_yaw_deg(const Eigen::Matrix3d& R);

/// "ACCEPTED: <explanation>" or "REJECTED (<reason>): <explanation>".
std::string verdict_line(const RecalibrationResult& result);

/// A pose for people, lines starting with `indent`: translation [m], roll / pitch / yaw and axis-angle [deg], the
/// 4x4 matrix.
std::string pose_lines(const Eigen::Isometry3d& T, const std::string& indent);

/// to_json(result) and "next_step" (next_step(reason), null when accepted).
nlohmann::json result_json(const RecalibrationResult& result);

}  // namespace recal::cli
