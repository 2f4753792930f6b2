#include <gtest/gtest.h>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_expect.hpp"
#include "simulated_cell.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/pipeline/verdict_advice.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;

// One simulated 10 cm camera bump for all tests of this file.
const fs::path& bumped_cell() {
  return testing::simulated_cell("--scenario camera-bump --variant x10 --seed 5");
}

TEST(CliRecalibrate, AcceptsABumpAndWritesTheCalibrationWithHistory) {
  const fs::path& cell = bumped_cell();
  testing::TempDir out;
  fs::copy_file(cell / "reference" / "calibration.json", out / "calibration.json");
  const auto r = run_cli("recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current") +
                         " --out " + q(out / "calibration.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "accepted");
  for (const char* key : {"reason", "T_reference_current", "T_world_camera", "translation_change_m",
                          "rotation_change_deg", "confidence", "timings_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"fitness", "inlier_rmse_m", "covariance_6x6", "translation_bound_m", "rotation_bound_deg",
                          "weakest_translation_world", "tolerance", "agreeing_patches"}) {
    EXPECT_TRUE(j["confidence"].contains(key)) << key;
  }
  EXPECT_NEAR(j["translation_change_m"].get<double>(), 0.10, 0.002);
  EXPECT_LT(j["ground_truth"]["translation_error_m"].get<double>(), 0.001);
  // The coarse estimate says which detector gave it: the first of the cascade for a 10 cm bump.
  EXPECT_EQ(j["coarse"]["source"], "keypoints");
  EXPECT_EQ(j["coarse"]["keypoint_detector"].get<std::string>().rfind("fast+brief", 0), 0u) << j["coarse"];
  // The store wrote the new pose and kept the old calibration.
  const Calibration written = read_calibration(out / "calibration.json");
  EXPECT_LT(translation_distance_m(written.T_world_camera, pose_from_json(j["T_world_camera"], "output")), 1e-9);
  ASSERT_TRUE(fs::is_directory(out / "calibration_history"));
  EXPECT_EQ(std::distance(fs::directory_iterator(out / "calibration_history"), fs::directory_iterator{}), 1);
}

// Whether the human output's "translation (x, y, z) m" line gives a translation within 0.5 mm of `expected`.
bool prints_translation_near(const std::string& out, const Eigen::Vector3d& expected) {
  const std::string label = "    translation (";
  const std::size_t at = out.find(label);
  if (at == std::string::npos) return false;
  Eigen::Vector3d printed;
  if (std::sscanf(out.c_str() + at + label.size(), "%lf, %lf, %lf) m", &printed.x(), &printed.y(), &printed.z()) != 3) {
    return false;
  }
  return (printed - expected).cwiseAbs().maxCoeff() <= 5e-4;
}

// A person reads the verdict, the new pose (translation, roll / pitch / yaw and the matrix) and where it went.
TEST(CliRecalibrate, HumanReadableByDefaultWithTheNewPoseAndTheFileWritten) {
  const fs::path& cell = bumped_cell();
  const std::string base = "recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current");
  const auto r = run_cli(base);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("ACCEPTED: ", 0), 0u) << r.out;
  EXPECT_EQ(r.out.find("(none)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error against ground truth"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("new T_world_camera"), std::string::npos) << r.out;
  EXPECT_TRUE(prints_translation_near(r.out, {0.1, -0.2, 1.4})) << r.out;
  EXPECT_NE(r.out.find("    roll -167.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("    [  0.000000   0.000000   0.000000   1.000000]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not written: --out FILE stores it"), std::string::npos) << r.out;

  testing::TempDir out;
  fs::copy_file(cell / "reference" / "calibration.json", out / "calibration.json");
  const auto stored = run_cli(base + " --out " + q(out / "calibration.json"));
  ASSERT_EQ(stored.exit_code, 0) << stored.err;
  const std::vector<fs::path> history{fs::directory_iterator(out / "calibration_history"), fs::directory_iterator{}};
  ASSERT_EQ(history.size(), 1u);
  EXPECT_NE(stored.out.find("written to " + (out / "calibration.json").string() +
                            " (the previous calibration is kept as " + history.front().string() + ")"),
            std::string::npos)
      << stored.out;
}

// An --out that cannot be written (read-only, under a file): the pose was computed and accepted, so the verdict
// and the pose are printed first, on stdout and in --json, the error on stderr, and the exit code is 3.
TEST(CliRecalibrate, ACalibrationThatCannotBeWrittenIsPrintedFirstAndExitsThree) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  testing::write_file(dir / "blocker", "a file\n");
  const std::string out = (dir / "blocker" / "calibration.json").string();
  const std::string base = "recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current") +
                           " --out " + q(out);
  const auto r = run_cli(base);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.out.rfind("ACCEPTED: ", 0), 0u) << r.out;
  EXPECT_TRUE(prints_translation_near(r.out, {0.1, -0.2, 1.4})) << r.out;
  EXPECT_NE(r.out.find("NOT WRITTEN to " + out), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("[recal] " + (dir / "blocker").string()), std::string::npos) << r.err;

  const auto j = run_cli(base + " --json");
  EXPECT_EQ(j.exit_code, 3) << j.err;
  const json result = json::parse(j.out);
  EXPECT_EQ(result["status"], "accepted");
  EXPECT_NEAR(pose_from_json(result["T_world_camera"], "output").translation().x(), 0.0999, 2e-4);
  EXPECT_FALSE(result.contains("written"));
  EXPECT_NE(result["write_error"].get<std::string>().find((dir / "blocker").string()), std::string::npos);
  EXPECT_EQ(std::count(j.err.begin(), j.err.end(), '\n'), 1) << j.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "blocker"));  // nothing else was written
}

// A rejection says what to do next, in the table and in the JSON.
TEST(CliRecalibrate, ARejectionNamesTheNextStep) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  fs::copy(cell / "current", dir / "blank", fs::copy_options::recursive);
  write_png16(dir / "blank" / "depth" / "000000.png", DepthImage(512, 424, 0));
  const std::string base = "recalibrate --reference " + q(cell / "reference") + " --current " + q(dir / "blank");
  const auto r = run_cli(base);
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("REJECTED (too_few_points): ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\n  next step: " + next_step(RejectReason::kTooFewPoints) + "\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("new T_world_camera"), std::string::npos) << r.out;
  const auto j = run_cli(base + " --json");
  ASSERT_EQ(j.exit_code, 1) << j.err;
  EXPECT_EQ(json::parse(j.out)["next_step"], next_step(RejectReason::kTooFewPoints));
  const auto accepted = run_cli("recalibrate --json --reference " + q(cell / "reference") + " --current " +
                                q(cell / "current"));
  ASSERT_EQ(accepted.exit_code, 0) << accepted.err;
  EXPECT_TRUE(json::parse(accepted.out)["next_step"].is_null());
}

// Pixels of an agreement picture that are mostly green (the same surface) and mostly red (a near miss).
std::pair<std::size_t, std::size_t> green_and_red(const ColorImage& picture) {
  std::size_t green = 0, red = 0;
  for (const Rgb8& px : picture.pixels) {  // r, g, b
    green += px[1] > 2 * px[0] && px[1] > 2 * px[2];
    red += px[0] > 2 * px[1] && px[0] > 2 * px[2];
  }
  return {green, red};
}

// The picture after a recalibration shows where the frames agree: nearly all green for the accepted bump, and a
// patch of the current frame pushed 2 cm back (a moved object) in red.
TEST(CliRecalibrate, TheAgreementPictureShowsWhereTheFramesDisagree) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  const std::string base = "recalibrate --reference " + q(cell / "reference");
  const auto r = run_cli(base + " --current " + q(cell / "current") + " --agreement-png " + q(dir / "ok.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const ColorImage ok = read_color_image(dir / "ok.png");
  ASSERT_EQ(ok.width, 512);
  ASSERT_EQ(ok.height, 424);
  const auto [ok_green, ok_red] = green_and_red(ok);
  EXPECT_GT(ok_green, ok.pixels.size() / 2);
  EXPECT_LT(ok_red, ok.pixels.size() / 100);

  fs::copy(cell / "current", dir / "moved", fs::copy_options::recursive);
  DepthImage depth = read_png16(dir / "moved" / "depth" / "000000.png");
  for (int v = 150; v < 300; ++v) {
    for (int u = 180; u < 330; ++u) {
      if (depth.at(u, v) != 0) depth.at(u, v) = static_cast<std::uint16_t>(depth.at(u, v) + 20);
    }
  }
  write_png16(dir / "moved" / "depth" / "000000.png", depth);
  const auto moved = run_cli(base + " --current " + q(dir / "moved") + " --agreement-png " + q(dir / "moved.png"));
  ASSERT_NE(moved.exit_code, 2) << moved.err;
  const auto [moved_green, moved_red] = green_and_red(read_color_image(dir / "moved.png"));
  EXPECT_GT(moved_red, 10 * ok_red + 5000) << "green " << moved_green;
}

TEST(CliRecalibrate, RejectedResultExitsOneAndWritesNothing) {
  const fs::path& cell = bumped_cell();
  testing::TempDir out;
  // A valid recording whose frame has no valid depth: computed, rejected, exit 1, no calibration written.
  const fs::path blank = out / "blank";
  fs::copy(cell / "current", blank, fs::copy_options::recursive);
  const fs::path depth = blank / "depth" / "000000.png";
  write_png16(depth, DepthImage(512, 424, 0));
  const auto r = run_cli("recalibrate --reference " + q(cell / "reference") + " --current " + q(blank) + " --out " +
                         q(out / "calibration.json") + " --json");
  ASSERT_EQ(r.exit_code, 1) << r.err << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "rejected");
  EXPECT_EQ(j["reason"], "too_few_points");
  EXPECT_FALSE(fs::exists(out / "calibration.json"));
}

TEST(CliRecalibrate, BadInputsExitTwoNamingTheProblem) {
  const fs::path& cell = bumped_cell();
  const std::string base = "recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current");
  expect_bad_input(run_cli(base + " --gravity 1,2"), "--gravity", "three finite numbers");
  testing::TempDir dir;
  testing::write_file(dir / "init.json", "{\"T_reference_current\": [[1,0,0,0],[0,2,0,0],[0,0,1,0],[0,0,0,1]]}");
  expect_bad_input(run_cli(base + " --init " + q(dir / "init.json")), "init.json", "rigid");
  expect_bad_input(run_cli("recalibrate --reference " + q(dir / "missing") + " --current " + q(cell / "current")),
                   "missing", "");
  // A current recording from another camera.
  fs::copy(cell / "current", dir / "other", fs::copy_options::recursive);
  json calibration = json::parse(testing::read_file(dir / "other" / "calibration.json"));
  calibration["camera"]["fx"] = 300.0;
  testing::write_file(dir / "other" / "calibration.json", calibration.dump());
  expect_bad_input(run_cli("recalibrate --reference " + q(cell / "reference") + " --current " + q(dir / "other")),
                   "other", "differs from the reference");
}

// The reference recording's own calibration.json as the store: run after run, the calibration is composed from the
// pose the reference was captured at, so the same pair gives the same file, byte for byte, and the motion is counted
// once (not once per run).
TEST(CliRecalibrate, RepeatingARecalibrationGivesTheSameCalibrationBitForBit) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  const fs::path reference = dir / "reference";
  fs::copy(cell / "reference", reference, fs::copy_options::recursive);
  const Calibration captured = read_calibration(reference / "calibration.json");
  const std::string command = "recalibrate --reference " + q(reference) + " --current " + q(cell / "current") +
                              " --out " + q(reference / "calibration.json") + " --json";
  std::vector<std::string> files;
  for (int run = 0; run < 3; ++run) {
    const auto r = run_cli(command);
    ASSERT_EQ(r.exit_code, 0) << "run " << run << ": " << r.err << r.out;
    files.push_back(testing::read_file(reference / "calibration.json"));
  }
  EXPECT_EQ(files[1], files[0]);
  EXPECT_EQ(files[2], files[0]);
  const Calibration written = read_calibration(reference / "calibration.json");
  ASSERT_TRUE(written.reference.has_value());
  EXPECT_EQ(written.reference->T_world_camera.matrix(), captured.T_world_camera.matrix());
  // The camera moved 10 cm once; three runs do not make it 30.
  EXPECT_NEAR(translation_distance_m(written.T_world_camera, captured.T_world_camera), 0.10, 0.002);
  // The history names what produced each calibration.
  ASSERT_TRUE(written.recalibration.has_value());
  EXPECT_EQ(written.recalibration->current_recording, (cell / "current").string());
  EXPECT_EQ(written.recalibration->current_frame, 0);
  EXPECT_EQ(written.recalibration->current_frame_checksum.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(std::distance(fs::directory_iterator(reference / "calibration_history"), fs::directory_iterator{}), 3);
}

TEST(CliRecalibrate, RefusesACalibrationWhosePoseDisagreesWithTheReference) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  // A calibration that already holds another pose (for instance one recalibrated by hand) and no anchor.
  json calibration = json::parse(testing::read_file(cell / "reference" / "calibration.json"));
  calibration["T_world_camera"][0][3] = calibration["T_world_camera"][0][3].get<double>() + 0.0097;
  testing::write_file(dir / "moved.json", calibration.dump());
  const std::string base = "recalibrate --reference " + q(cell / "reference") + " --current " + q(cell / "current") +
                           " --calibration " + q(dir / "moved.json");
  expect_bad_input(run_cli(base + " --out " + q(dir / "out.json")), "moved.json",
                   "9.700 mm and 0.0000 deg away from the one in");
  EXPECT_FALSE(fs::exists(dir / "out.json"));

  // Stated as re-captured, its pose becomes the anchor, and the written calibration says so.
  const auto r = run_cli(base + " --reference-recaptured --out " + q(dir / "out.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const Calibration written = read_calibration(dir / "out.json");
  ASSERT_TRUE(written.reference && written.recalibration);
  EXPECT_LT(translation_distance_m(written.reference->T_world_camera,
                                   pose_from_json(calibration["T_world_camera"], "moved.json")),
            1e-12);
  EXPECT_TRUE(written.recalibration->reference_recaptured);
}

TEST(CliRecalibrate, RefusesACalibrationARecalibrationReplacedWithoutAnAnchor) {
  const fs::path& cell = bumped_cell();
  testing::TempDir dir;
  const fs::path reference = dir / "reference";
  fs::copy(cell / "reference", reference, fs::copy_options::recursive);
  // What an older recal left behind: calibration.json replaced in place, the previous one in the history.
  fs::create_directories(reference / "calibration_history");
  fs::copy_file(reference / "calibration.json", reference / "calibration_history" / "20260101T000000.000000Z-1-0.json");
  expect_bad_input(run_cli("recalibrate --reference " + q(reference) + " --current " + q(cell / "current")),
                   "calibration.json", "without recording the pose the reference was captured at");
}

}  // namespace
}  // namespace recal

namespace recal {
namespace {

// The reference model is saved beside the calibration by the first run and read back by the next, which gives
// the same pose bit for bit; a damaged file is built again with one message, and the calibration is not touched.
TEST(CliRecalibrate, SavesTheReferenceModelOnceAndLoadsItNextTime) {
  const fs::path& cell = testing::simulated_cell("--scenario camera-bump --variant x10 --seed 5");
  testing::TempDir dir;
  fs::copy(cell / "reference", dir / "reference", fs::copy_options::recursive);
  fs::remove(dir / "reference" / "calibration.refmodel");
  const std::string calibration = testing::read_file(dir / "reference" / "calibration.json");
  const std::string command =
      "recalibrate --reference " + q(dir / "reference") + " --current " + q(cell / "current") + " --json";
  auto run = [&](const std::string& extra) {
    const auto r = run_cli(command + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    return json::parse(r.out);
  };
  const json built = run("");
  EXPECT_EQ(built["reference_model"]["source"], "built");
  EXPECT_EQ(built["reference_model"]["rebuilt_because"], "no saved model yet");
  ASSERT_TRUE(fs::exists(dir / "reference" / "calibration.refmodel"));
  const json loaded = run("");
  EXPECT_EQ(loaded["reference_model"]["source"], "loaded");
  EXPECT_EQ(loaded["T_world_camera"], built["T_world_camera"]);
  EXPECT_EQ(loaded["T_reference_current"], built["T_reference_current"]);

  std::string bytes = testing::read_file(dir / "reference" / "calibration.refmodel");
  bytes.resize(bytes.size() / 2);
  testing::write_file(dir / "reference" / "calibration.refmodel", bytes);
  const json rebuilt = run("");
  EXPECT_EQ(rebuilt["reference_model"]["source"], "built");
  EXPECT_NE(rebuilt["reference_model"]["rebuilt_because"].get<std::string>().find("damaged"), std::string::npos);
  EXPECT_EQ(rebuilt["T_world_camera"], built["T_world_camera"]);
  EXPECT_FALSE(run(" --no-saved-model").contains("reference_model"));
  EXPECT_EQ(testing::read_file(dir / "reference" / "calibration.json"), calibration);
}

}  // namespace
}  // namespace recal
