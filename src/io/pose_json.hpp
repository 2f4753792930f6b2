#pragma once
// 4x4 pose matrices in JSON (internal to recal_io).

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

namespace recal::io_detail {

/// A row-major 4x4 nested array holding a rigid transform (rotation orthonormal within 1e-6, last row 0 0 0 1).
/// Errors name `context` (the file) and `field`.
Eigen::Isometry3d parse_pose(const nlohmann::json& json, const std::string& field, const std::string& context);

/// Three finite numbers.
Eigen::Vector3d parse_vector3(const nlohmann::json& json, const std::string& field, const std::string& context);

}  // namespace recal::io_detail
