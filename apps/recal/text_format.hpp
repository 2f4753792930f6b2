#pragma once
// Numbers as the CLI prints them for people.

#include <Eigen/Core>
#include <string>

namespace recal::cli {

/// `value` with `digits` decimals: fixed(0.12345, 3) == "0.123".
std::string fixed(double value, int digits);
/// "(x, y, z)" with `digits` decimals.
std::string vector_text(const Eigen::Vector3d& v, int digits = 3);

}  // namespace recal::cli
