#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_expect.hpp"
#include "simulated_cell.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/recording.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;

constexpr double kMinShare = 0.05;  // the least share of the first frame the workspace must hold

// One simulated 10 cm camera bump for all tests of this file.
const fs::path& bumped_cell() {
  return testing::simulated_cell("--scenario camera-bump --variant x10 --seed 5");
}

// A copy of the cell's reference recording to set up.
fs::path copy_of_reference(const testing::TempDir& dir) {
  fs::copy(bumped_cell() / "reference", dir / "reference", fs::copy_options::recursive);
  return dir / "reference";
}

std::string first_frame_checksum(const fs::path& recording) {
  const RecordingReader r(recording);
  return frame_checksum(r.read_frame(r.frame_indices().front()));
}

// The simulated camera looks down on the bench from 1.4 m: roll -167.9 deg about the world's x axis.
const Eigen::Isometry3d kPose = make_pose_rpy(deg_to_rad(-167.5), deg_to_rad(1.5), deg_to_rad(-2.0),
                                              Eigen::Vector3d(0.02, -0.21, 1.39));

// Each form of the pose gives the same T_world_camera; the file records it as the pose the recording's first frame
// was captured at, and keeps the previous file in its history.
TEST(CliCalibrationSet, EveryPoseFormSetsThePoseAndItsReferenceAnchor) {
  const Eigen::Matrix4d M = kPose.matrix();
  std::string matrix;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix += (matrix.empty() ? "" : ",") + json(M(r, c)).dump();
  }
  const Eigen::Quaterniond qn(kPose.linear());
  const std::string quaternion = json(qn.x()).dump() + "," + json(qn.y()).dump() + "," + json(qn.z()).dump() + "," +
                                 json(qn.w()).dump();
  const std::string forms[] = {
      "--matrix '" + matrix + "'",
      "--translation 0.02,-0.21,1.39 --quaternion " + quaternion,
      "--translation 0.02,-0.21,1.39 --roll-deg -167.5 --pitch-deg 1.5 --yaw-deg -2",
  };
  for (const std::string& form : forms) {
    SCOPED_TRACE(form);
    testing::TempDir dir;
    const fs::path reference = copy_of_reference(dir);
    const auto r = run_cli("calibration set " + q(reference) + " " + form);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Calibration c = read_calibration(reference / "calibration.json");
    EXPECT_LT(translation_distance_m(c.T_world_camera, kPose), 1e-12);
    EXPECT_LT(rotation_distance_rad(c.T_world_camera, kPose), 1e-9);
    ASSERT_TRUE(c.reference.has_value());
    EXPECT_EQ(c.reference->T_world_camera.matrix(), c.T_world_camera.matrix());
    EXPECT_EQ(c.reference->frame_checksum, first_frame_checksum(reference));
    EXPECT_FALSE(c.recalibration.has_value());
    const std::vector<fs::path> history{fs::directory_iterator(reference / "calibration_history"),
                                        fs::directory_iterator{}};
    ASSERT_EQ(history.size(), 1u);
    EXPECT_NE(r.out.find("(the previous calibration is kept as " + history.front().string() + ")"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("    translation (0.0200, -0.2100, 1.3900) m"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("    roll -167.500, pitch 1.500, yaw -2.000 deg"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
  }
}

// A rotation typed with four decimals is not orthonormal: refused, naming the flag that makes it one; with it, the
// nearest rotation is written and the output says so. The same for a quaternion.
TEST(CliCalibrationSet, ARotationTypedWithFewDecimalsNeedsOrthonormalise) {
  testing::TempDir dir;
  const fs::path reference = copy_of_reference(dir);
  const std::string before = testing::read_file(reference / "calibration.json");
  const std::string typed = " --matrix '1 0 0 0.0; 0 -0.9778 0.2095 -0.2; 0 -0.2095 -0.9778 1.4; 0 0 0 1'";
  expect_bad_input(run_cli("calibration set " + q(reference) + typed), "--matrix",
                   "is not orthonormal within 1e-6 (|R^T R - I| = 1.7e-05, det R = 0.999983), as happens when it "
                   "is typed with few decimals; add --orthonormalise to use the nearest rotation");
  EXPECT_EQ(testing::read_file(reference / "calibration.json"), before);
  EXPECT_FALSE(fs::exists(reference / "calibration_history"));

  const auto r = run_cli("calibration set " + q(reference) + typed + " --orthonormalise");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rotation orthonormalised (|R^T R - I| = 1.7e-05"), std::string::npos) << r.out;
  const Calibration c = read_calibration(reference / "calibration.json");
  EXPECT_TRUE(is_rigid(c.T_world_camera.matrix(), 1e-12));
  EXPECT_NEAR(c.T_world_camera.linear()(1, 1), -0.9778, 1e-4);
  EXPECT_EQ(c.T_world_camera.translation(), Eigen::Vector3d(0, -0.2, 1.4));

  expect_bad_input(run_cli("calibration set " + q(reference) + " --quaternion -0.9893,0,0,0.1047"), "--quaternion",
                   "has norm 0.9948249, not 1");
  const auto normalised =
      run_cli("calibration set " + q(reference) + " --quaternion -0.9945,0,0,0.1047 --orthonormalise");
  ASSERT_EQ(normalised.exit_code, 0) << normalised.err;
  EXPECT_NE(normalised.out.find("quaternion normalised"), std::string::npos) << normalised.out;
  // The rotation alone keeps the translation.
  EXPECT_EQ(read_calibration(reference / "calibration.json").T_world_camera.translation(),
            Eigen::Vector3d(0, -0.2, 1.4));
}

// The pose set is the one the reference frames were captured at: a recalibration composes the motion it finds
// onto it, whatever T_world_camera held before.
TEST(CliCalibrationSet, RecalibrationsComposeFromThePoseSet) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  const fs::path reference = copy_of_reference(dir);
  ASSERT_EQ(run_cli("calibration set " + q(reference) + " --translation 0.52,-0.2,1.4").exit_code, 0);
  const Calibration set = read_calibration(reference / "calibration.json");
  const auto r = run_cli("recalibrate --reference " + q(reference) + " --current " + q(cell / "current") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json j = json::parse(r.out);
  const Eigen::Isometry3d motion = pose_from_json(j["T_reference_current"], "output");
  const Eigen::Isometry3d composed = set.T_world_camera * motion;
  EXPECT_LT(translation_distance_m(pose_from_json(j["T_world_camera"], "output"), composed), 1e-9);
  EXPECT_NEAR(motion.translation().norm(), 0.10, 0.002);
}

// A box around picked points, with a margin: world points, or pixels of the first frame lifted through its depth.
TEST(CliCalibrationSet, WorkspaceFromCornersOrAroundPickedPoints) {
  testing::TempDir dir;
  const fs::path reference = copy_of_reference(dir);
  auto box = [&] { return *read_calibration(reference / "calibration.json").workspace_world; };
  ASSERT_EQ(run_cli("calibration set " + q(reference) + " --workspace-min -0.8,-0.4,-0.05 --workspace-max 0.8,0.4,0.5")
                .exit_code,
            0);
  EXPECT_EQ(box().min, Eigen::Vector3d(-0.8, -0.4, -0.05));
  EXPECT_EQ(box().max, Eigen::Vector3d(0.8, 0.4, 0.5));

  const auto around = run_cli("calibration set " + q(reference) + " --workspace-around -0.7,-0.3,0" +
                              " --workspace-around 0.7,0.3,0.3 --workspace-margin-m 0.1");
  ASSERT_EQ(around.exit_code, 0) << around.err;
  EXPECT_LT((box().min - Eigen::Vector3d(-0.8, -0.4, -0.1)).norm(), 1e-12);
  EXPECT_LT((box().max - Eigen::Vector3d(0.8, 0.4, 0.4)).norm(), 1e-12);
  EXPECT_NE(around.out.find("% of the valid points of " + reference.string() + "'s first frame"), std::string::npos)
      << around.out;

  // Pixels of the first frame, lifted through their depth and the capture pose.
  const RecordingReader recording(reference);
  const Frame first = recording.read_frame(0);
  const Calibration& c = recording.calibration();
  AlignedBox expected{Eigen::Vector3d::Constant(1e9), Eigen::Vector3d::Constant(-1e9)};
  std::string flags;
  for (const auto& [u, v] : {std::pair{150, 120}, std::pair{360, 120}, std::pair{150, 300}, std::pair{360, 300}}) {
    const std::uint16_t raw = first.depth.at(u, v);
    ASSERT_TRUE(c.is_valid_depth(raw)) << u << "," << v;
    const Eigen::Vector3d p = c.T_world_camera * (c.depth_scale_m * raw * c.camera.unproject(Eigen::Vector2d(u, v)));
    expected.min = expected.min.cwiseMin(p);
    expected.max = expected.max.cwiseMax(p);
    flags += " --workspace-around-pixel " + std::to_string(u) + "," + std::to_string(v);
  }
  const auto pixels = run_cli("calibration set " + q(reference) + " --json" + flags);
  ASSERT_EQ(pixels.exit_code, 0) << pixels.err;
  EXPECT_LT((box().min - (expected.min - Eigen::Vector3d::Constant(0.05))).norm(), 1e-9);
  EXPECT_LT((box().max - (expected.max + Eigen::Vector3d::Constant(0.05))).norm(), 1e-9);
  EXPECT_GT(json::parse(pixels.out)["workspace_share"].get<double>(), kMinShare);
}

// A file outside a recording has no frames to anchor its pose to: set with --reference it records the recording's
// first frame; without, a note says what is missing.
TEST(CliCalibrationSet, AFileOutsideARecordingTakesItsAnchorFromReference) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  fs::copy_file(cell / "reference" / "calibration.json", dir / "cell.json");
  const auto alone = run_cli("calibration set " + q(dir / "cell.json") + " --translation 0,-0.2,1.41");
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  EXPECT_NE(alone.err.find("[recal] note: " + (dir / "cell.json").string() + " is not a recording's calibration"),
            std::string::npos)
      << alone.err;
  EXPECT_FALSE(read_calibration(dir / "cell.json").reference.has_value());

  const auto anchored = run_cli("calibration set " + q(dir / "cell.json") + " --translation 0,-0.2,1.4 --reference " +
                                q(cell / "reference"));
  ASSERT_EQ(anchored.exit_code, 0) << anchored.err;
  EXPECT_EQ(anchored.err, "");
  const Calibration c = read_calibration(dir / "cell.json");
  ASSERT_TRUE(c.reference.has_value());
  EXPECT_EQ(c.reference->frame_checksum, first_frame_checksum(cell / "reference"));
}

// The checks are there for slips; --force writes what was asked for anyway.
TEST(CliCalibrationSet, ForceWritesWhatThePlausibilityChecksRefuse) {
  testing::TempDir dir;
  const fs::path reference = copy_of_reference(dir);
  expect_bad_input(run_cli("calibration set " + q(reference) + " --translation 0,-200,1400"),
                   (reference / "calibration.json").string(), "did you type millimetres?");
  ASSERT_EQ(run_cli("calibration set " + q(reference) + " --translation 0,-200,1400 --force").exit_code, 0);
  EXPECT_EQ(read_calibration(reference / "calibration.json").T_world_camera.translation(),
            Eigen::Vector3d(0, -200, 1400));
}

TEST(CliCalibrationSet, HelpAndUsage) {
  const auto help = run_cli("calibration set --help");
  ASSERT_EQ(help.exit_code, 0);
  for (const char* text : {"--matrix", "--quaternion", "--roll-deg", "--orthonormalise", "--workspace-around-pixel",
                           "R = Rz(yaw) Ry(pitch) Rx(roll)", "more than 10 m", "less than 5%", "--force"}) {
    EXPECT_NE(help.out.find(text), std::string::npos) << text;
  }
  EXPECT_EQ(run_cli("calibration").exit_code, 2);
  testing::TempDir dir;
  const fs::path reference = copy_of_reference(dir);
  expect_bad_input(run_cli("calibration set " + q(reference)), "nothing to set", "give the pose");
  expect_bad_input(run_cli("calibration set " + q(reference) + " --matrix 1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1 "
                           "--translation 0,0,1"),
                   "--matrix", "does not go with --translation");
  expect_bad_input(run_cli("calibration set " + q(reference) + " --translation 0,0,1 --orthonormalise"),
                   "--orthonormalise", "applies to a rotation given by --matrix or --quaternion");
}

}  // namespace
}  // namespace recal
