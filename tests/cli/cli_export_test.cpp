#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_expect.hpp"
#include "simulated_cell.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "support/test_data.hpp"

// recal export and recalibrate --export, read back here with nlohmann::json and a scan of the URDF's origin;
// tests/python/test_export.py reads every format back with a YAML parser, an XML parser and Python's own.
namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;

fs::path write_pose(const testing::TempDir& dir, const Eigen::Isometry3d& T) {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.T_world_camera = T;
  write_calibration(dir / "calibration.json", c);
  return dir / "calibration.json";
}

double max_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// The URDF joint's origin: xyz and fixed-axis rpy.
Eigen::Isometry3d urdf_origin(const std::string& text) {
  const std::size_t at = text.find("<origin xyz=\"");
  EXPECT_NE(at, std::string::npos) << text;
  double x, y, z, roll, pitch, yaw;
  EXPECT_EQ(std::sscanf(text.c_str() + at, "<origin xyz=\"%lf %lf %lf\" rpy=\"%lf %lf %lf\"", &x, &y, &z, &roll, &pitch,
                        &yaw),
            6)
      << text;
  return make_pose_rpy(roll, pitch, yaw, Eigen::Vector3d(x, y, z));
}

TEST(CliExport, JsonAndUrdfReadBackToThePoseAtEveryPitchGimbalLockIncluded) {
  for (const double pitch_deg : {0.0, 37.0, 89.9999, 90.0, -90.0}) {
    SCOPED_TRACE(pitch_deg);
    testing::TempDir dir;
    const Eigen::Isometry3d T =
        make_pose_rpy(deg_to_rad(-167.9), deg_to_rad(pitch_deg), deg_to_rad(33.0), Eigen::Vector3d(0.1, -0.2, 1.4));
    const fs::path file = write_pose(dir, T);
    const auto j = run_cli("export " + q(file) + " --format json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const json parsed = json::parse(j.out);
    EXPECT_EQ(parsed["parent_frame"], "world");
    EXPECT_EQ(parsed["child_frame"], "camera_depth_optical_frame");
    EXPECT_NE(parsed["direction"].get<std::string>().find("parent -> child"), std::string::npos);
    EXPECT_LT(max_difference(pose_from_json(parsed["T_parent_child"], "export"), T), 1e-12);
    const auto u = run_cli("export " + q(file) + " --format urdf");
    ASSERT_EQ(u.exit_code, 0) << u.err;
    EXPECT_LT(max_difference(urdf_origin(u.out), T), 1e-9);
  }
}

TEST(CliExport, OutWritesOnlyTheFileAndFlagsNameTheFrames) {
  testing::TempDir dir;
  const fs::path file = write_pose(dir, make_pose(Eigen::Vector3d::UnitX(), 2.9, Eigen::Vector3d(0, -0.2, 1.4)));
  const auto r = run_cli("export " + q(dir.path()) + " --format easy-handeye --parent base_link --child cam_optical"
                         " --out " + q(dir / "cam.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  std::ifstream in(dir / "cam.yaml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("robot_base_frame: base_link\ntracking_base_frame: cam_optical\n"), std::string::npos);
  EXPECT_NE(text.str().find("# Direction: parent -> child, base_link -> cam_optical"), std::string::npos);
}

TEST(CliExport, BadInputExitsTwoNamingTheProblem) {
  testing::TempDir dir;
  const fs::path file = write_pose(dir, Eigen::Isometry3d::Identity());
  expect_bad_input(run_cli("export " + q(file) + " --format tf2-static --child 'a b'"), "--child",
                   "child_frame must be a ROS frame name");
  expect_bad_input(run_cli("export " + q(file) + " --format json --parent camera_depth_optical_frame"), "--parent",
                   "parent_frame and child_frame must differ");
  expect_bad_input(run_cli("export " + q(dir / "missing.json") + " --format json"), "missing.json", "does not exist");
  EXPECT_EQ(run_cli("export " + q(file) + " --format sdf").exit_code, 2);
}

TEST(CliExport, RecalibrateExportsTheWrittenCalibrationBesideIt) {
  const fs::path& cell = testing::simulated_cell("--scenario camera-bump --variant x10 --seed 5");
  testing::TempDir out;
  fs::copy_file(cell / "reference" / "calibration.json", out / "calibration.json");
  const auto r = run_cli("recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current") +
                         " --out " + q(out / "calibration.json") + " --export json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("exported to " + (out / "calibration.transform.json").string()), std::string::npos) << r.out;
  std::ifstream in(out / "calibration.transform.json");
  const json exported = json::parse(in);
  EXPECT_EQ(max_difference(pose_from_json(exported["T_parent_child"], "export"),
                           read_calibration(out / "calibration.json").T_world_camera),
            0.0);
  const auto usage = run_cli("recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current") +
                             " --export urdf");
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("--export writes beside the calibration --out writes"), std::string::npos) << usage.err;
}

}  // namespace
}  // namespace recal
