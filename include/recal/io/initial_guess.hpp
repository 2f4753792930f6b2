#pragma once
// An initial guess of a registration's pose, as `recal register --init` and `recal recalibrate --init` take it:
// JSON with the 4x4 row-major matrix under `field` (e.g. "T_reference_current") or the bare 4x4 nested array, or
// 16 whitespace-separated numbers (row-major).
//
// Thread-safety: a plain function.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

namespace recal {

/// Throws recal::Error naming the file when it cannot be read, a JSON object lacks `field`, or the matrix is not
/// a rigid transform (JSON: within 1e-6, as every pose recal writes; 16 typed numbers: within 1e-4, then made
/// exactly orthonormal).
Eigen::Isometry3d read_initial_guess(const std::filesystem::path& file, const std::string& field);

}  // namespace recal
