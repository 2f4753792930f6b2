#pragma once
// Numbers as the CLI prints them for people and reads them from flags.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace recal::cli {

/// `value` with `digits` decimals: fixed(0.12345, 3) == "0.123"; one that rounds to zero is "0.000", never "-0.000".
std::string fixed(double value, int digits);
/// `value` as d.ddde-XX with `digits` decimals: scientific(1.69e-5, 1) == "1.7e-05".
std::string scientific(double value, int digits);
/// "(x, y, z)" with `digits` decimals.
std::string vector_text(const Eigen::Vector3d& v, int digits = 3);

/// A flag's value as exactly `count` finite numbers separated by commas, semicolons or spaces ("0.1,-0.2,1.5"; a
/// matrix pasted row by row). Throws recal::Error (usage): "<flag> must be three finite numbers <form> (got '...')".
std::vector<double> numbers_from_text(const std::string& text, std::size_t count, const std::string& flag,
                                      const std::string& form);
/// The three numbers of numbers_from_text as a vector.
Eigen::Vector3d vector_from_text(const std::string& text, const std::string& flag, const std::string& form);

}  // namespace recal::cli
