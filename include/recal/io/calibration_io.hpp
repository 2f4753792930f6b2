#pragma once
// calibration.json (format "recal-calibration/1", docs/FORMATS.md): read with full validation, write atomically.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "recal/core/calibration.hpp"

namespace recal {

/// Parses and validates; errors name `context` (the file) and the field: "calibration.json: camera.fx must be ...".
Calibration calibration_from_json(const nlohmann::json& json, const std::string& context);
nlohmann::json calibration_to_json(const Calibration& calibration);

/// Reads and validates a calibration file. Throws recal::Error naming the file and the field.
Calibration read_calibration(const std::filesystem::path& file);
/// Writes atomically: a temporary file in the same directory, flushed and fsync'ed, then renamed over `file`.
/// A crash at any point leaves either the old or the new file, complete.
void write_calibration(const std::filesystem::path& file, const Calibration& calibration);

/// The "camera" object of calibration.json.
nlohmann::json intrinsics_to_json(const Intrinsics& camera);
/// One line for people: "512x424 px, fx 366.38 fy 367.14 cx 255.65 cy 203.98, Brown-Conrady distortion".
std::string describe_camera(const Intrinsics& camera);

/// Pose helpers shared by every JSON reader: a 4x4 nested array, row-major. Errors name `context`.
Eigen::Isometry3d pose_from_json(const nlohmann::json& json, const std::string& context);
nlohmann::json pose_to_json(const Eigen::Isometry3d& T);

}  // namespace recal
