// ground_truth.json reader: any bytes; what it accepts must be written and read back unchanged.
#include "fuzz_target.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/recording.hpp"

namespace {

using namespace recal;

nlohmann::json truth_json(const GroundTruth& truth) {
  nlohmann::json frames = nlohmann::json::array();
  for (const FrameTruth& f : truth.frames) {
    nlohmann::json j = {{"index", f.index}, {"T_world_camera", pose_to_json(f.T_world_camera)}};
    if (f.T_world_bench) j["T_world_bench"] = pose_to_json(*f.T_world_bench);
    if (f.people_mask) j["people_mask"] = *f.people_mask;
    frames.push_back(j);
  }
  return {{"frames", frames}, {"scenario", truth.scenario}};
}

void write_seeds(const std::filesystem::path& dir) {
  GroundTruth truth;
  truth.frames.push_back({0, make_pose_rpy(0.1, 0.2, 0.3, Eigen::Vector3d(1, 2, 3)), std::nullopt, std::nullopt});
  truth.frames.push_back({7, Eigen::Isometry3d::Identity(), make_pose_rpy(0, 0, 0.5, Eigen::Vector3d(0.1, 0, 0)),
                          std::string("masks/000007.png")});
  truth.scenario = {{"name", "bump"}, {"seed", 42}, {"motion", {{"translation_m", {0.01, 0, 0}}}}, {"notes", {"a"}}};
  write_ground_truth(dir / "truth.json", truth);
  write_ground_truth(dir / "empty.json", GroundTruth{});
}

void fuzz_one(std::string_view input) {
  const auto file = fuzz::write_scratch_file("ground_truth.json", input);
  const GroundTruth truth = read_ground_truth(file);
  const auto copy = fuzz::scratch_dir() / "written.json";
  write_ground_truth(copy, truth);
  fuzz::check(truth_json(read_ground_truth(copy)) == truth_json(truth),
              "a ground truth read back differs from the ground truth written");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
