#include "recal/io/initial_guess.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"

namespace recal {

Eigen::Isometry3d read_initial_guess(const std::filesystem::path& file, const std::string& field) {
  const std::string name = file.string();
  std::ifstream in(file);
  if (!in) throw Error(name, "cannot read the initial guess");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_discarded()) {
    if (!parsed.is_object()) return pose_from_json(parsed, name);
    if (!parsed.contains(field)) throw Error(name, "missing field " + field);
    return pose_from_json(parsed[field], name + ": " + field);
  }
  std::istringstream numbers(text);
  Eigen::Matrix4d M;
  for (int k = 0; k < 16; ++k) {
    if (!(numbers >> M(k / 4, k % 4))) {
      throw Error(name, "expected JSON with " + field + ", a JSON 4x4 matrix or 16 numbers (row-major)");
    }
  }
  std::string rest;
  if (numbers >> rest) throw Error(name, "more than 16 numbers in the initial guess");
  return to_pose_checked(M, name, 1e-4);
}

}  // namespace recal
