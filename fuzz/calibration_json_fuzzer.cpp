// calibration.json reader: any bytes; what it accepts must be written and read back unchanged.
#include <nlohmann/json.hpp>

#include "fuzz_target.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"

namespace {

using namespace recal;

Calibration seed_calibration(bool everything) {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.T_world_camera = make_pose_rpy(0.1, -0.2, 0.3, Eigen::Vector3d(0.5, -0.25, 1.2));
  if (everything) {
    c.camera.distortion.k4 = 0.01;
    c.depth_range_m = std::make_pair(0.5, 4.5);
    c.invalid_depth_values = {0, 65526, 65535};
    c.workspace_world = AlignedBox{Eigen::Vector3d(-0.8, -0.4, -0.05), Eigen::Vector3d(0.8, 0.4, 0.5)};
    c.keypoint_detector = "orb";
  }
  return c;
}

void write_seeds(const std::filesystem::path& dir) {
  write_calibration(dir / "minimal.json", seed_calibration(false));
  write_calibration(dir / "everything.json", seed_calibration(true));
  // The example of the format's documentation, as a user would type it.
  fuzz::write_seed(dir, "documented.json", R"({
  "format": "recal-calibration/1",
  "camera": { "model": "pinhole", "width": 512, "height": 424,
              "fx": 365.5, "fy": 365.5, "cx": 254.9, "cy": 205.4,
              "distortion": { "model": "brown_conrady", "k1": 0, "k2": 0, "p1": 0, "p2": 0, "k3": 0 } },
  "depth_scale_m": 0.001,
  "invalid_depth_values": [0, 65535],
  "T_world_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
  "workspace_world": { "min": [-0.8, -0.4, -0.05], "max": [0.8, 0.4, 0.5] }
})");
}

void fuzz_one(std::string_view input) {
  const auto file = fuzz::write_scratch_file("calibration.json", input);
  const Calibration calibration = read_calibration(file);
  const auto copy = fuzz::scratch_dir() / "written.json";
  write_calibration(copy, calibration);
  fuzz::check(calibration_to_json(read_calibration(copy)) == calibration_to_json(calibration),
              "a calibration read back differs from the calibration written");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
