#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/recording.hpp"
#include "cli_expect.hpp"
#include "simulated_cell.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;




Calibration calibration(int w, int h) {
  Calibration c;
  c.camera.width = w;
  c.camera.height = h;
  c.camera.fx = c.camera.fy = 100;
  c.camera.cx = (w - 1) / 2.0;
  c.camera.cy = (h - 1) / 2.0;
  c.T_world_camera = make_pose_rpy(0, 0, 0.5, Eigen::Vector3d(0.1, 0.2, 1.5));
  c.workspace_world = AlignedBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 0.5)};
  return c;
}

// Two 10x8 frames: frame 0 has 60 of 80 pixels valid at 1.000 m, frame 1 all 80 at 2.000 m except 65535 codes.
fs::path write_recording(const fs::path& dir) {
  RecordingWriter w(dir, calibration(10, 8));
  Frame f0;
  f0.index = 0;
  f0.depth = DepthImage(10, 8, 1000);
  for (int u = 0; u < 10; ++u) {
    f0.depth.at(u, 0) = 0;
    f0.depth.at(u, 1) = 65535;
  }
  f0.ir = IrImage(10, 8, 500);
  w.write_frame(f0);
  Frame f1;
  f1.index = 1;
  f1.depth = DepthImage(10, 8, 2000);
  f1.ir = IrImage(10, 8, 700);
  w.write_frame(f1);
  GroundTruth truth;
  truth.frames.push_back({0, Eigen::Isometry3d::Identity(), std::nullopt, std::nullopt});
  truth.scenario = {{"name", "unit"}};
  w.write_ground_truth(truth);
  return dir;
}

TEST(CliInfo, RecordingSummaryAsJson) {
  testing::TempDir dir;
  const fs::path rec = write_recording(dir / "rec");
  const auto r = run_cli("info " + q(rec) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["type"], "recording");
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["width"], 10);
  EXPECT_EQ(j["height"], 8);
  EXPECT_EQ(j["has_ir"], true);
  EXPECT_EQ(j["has_color"], false);
  EXPECT_DOUBLE_EQ(j["valid_pixel_ratio"]["min"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["valid_pixel_ratio"]["max"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["valid_pixel_ratio"]["mean"].get<double>(), 0.875);
  EXPECT_DOUBLE_EQ(j["depth_m"]["min"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["depth_m"]["max"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["depth_m"]["median"].get<double>(), 2.0);  // 80 of 140 valid pixels are at 2 m
  EXPECT_EQ(j["ground_truth"]["frames"], 1);
  EXPECT_EQ(j["ground_truth"]["scenario"]["name"], "unit");
  EXPECT_EQ(j["calibration"]["camera"]["fx"], 100.0);
  const auto limited = run_cli("info " + q(rec) + " --json --max-frames 1");
  EXPECT_EQ(json::parse(limited.out)["frames_examined"], 1);
}

TEST(CliInfo, RecordingSummaryForPeople) {
  testing::TempDir dir;
  const auto r = run_cli("info " + q(write_recording(dir / "rec")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames:"), std::string::npos);
  EXPECT_NE(r.out.find("10x8 px"), std::string::npos);
  EXPECT_NE(r.out.find("mean 87.5%, min 75.0%, max 100.0%"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1.000 .. 2.000 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("IR:"), std::string::npos);
  EXPECT_NE(r.out.find("1 frames (scenario \"unit\")"), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
}

// The share of the first frame's valid points that lie inside the workspace, placed where the frame was captured:
// the recording's box (z up to 0.5 m) misses frame 0's points at z 2.5 m.
TEST(CliInfo, RecordingShowsTheShareOfTheFirstFrameInsideTheWorkspace) {
  testing::TempDir dir;
  const fs::path rec = write_recording(dir / "rec");
  const auto missed = run_cli("info " + q(rec));
  ASSERT_EQ(missed.exit_code, 0) << missed.err;
  EXPECT_NE(missed.out.find("holds 0.0% of the first frame's valid points (too few: see recal calibration set --help)"),
            std::string::npos)
      << missed.out;
  EXPECT_EQ(json::parse(run_cli("info " + q(rec) + " --json").out)["workspace_share"], 0.0);

  Calibration c = read_calibration(rec / "calibration.json");
  c.workspace_world = AlignedBox{Eigen::Vector3d(-1, -1, 2), Eigen::Vector3d(1, 1, 3)};
  write_calibration(rec / "calibration.json", c);
  const auto held = run_cli("info " + q(rec));
  EXPECT_NE(held.out.find("m (world), holds 100.0% of the first frame's valid points\n"), std::string::npos)
      << held.out;
  EXPECT_EQ(json::parse(run_cli("info " + q(rec) + " --json").out)["workspace_share"], 1.0);
}

TEST(CliInfo, PointCloudSummary) {
  testing::TempDir dir;
  PointCloud c;
  c.width = 3;
  c.height = 2;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points = {{0, 0, 1}, {1, 2, 3}, {nan, nan, nan}, {-1, 0, 2}, {0, 5, 1}, {nan, nan, nan}};
  c.valid = {1, 1, 0, 1, 1, 0};
  write_pcd(dir / "c.pcd", c, PcdEncoding::kBinaryCompressed);
  const auto r = run_cli("info " + q(dir / "c.pcd") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["points"], 6);
  EXPECT_EQ(j["valid_points"], 4);
  EXPECT_EQ(j["organized"], true);
  EXPECT_EQ(j["width"], 3);
  EXPECT_EQ(j["height"], 2);
  EXPECT_EQ(j["encoding"], "binary_compressed");
  EXPECT_EQ(j["fields"], json({"x", "y", "z"}));
  EXPECT_EQ(j["bounding_box_m"]["min"], json({-1.0, 0.0, 1.0}));
  EXPECT_EQ(j["bounding_box_m"]["max"], json({1.0, 5.0, 3.0}));
  const auto text = run_cli("info " + q(dir / "c.pcd"));
  EXPECT_NE(text.out.find("6 (organized 3x2, 4 valid)"), std::string::npos) << text.out;
}

TEST(CliInfo, RealPclCloud) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/office1_keypoints.pcd");
  const auto r = run_cli("info " + q(file) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["points"], 1318);
  EXPECT_EQ(j["fields"], json({"x", "y", "z", "intensity"}));
  EXPECT_EQ(j["attributes"], json({"intensities"}));
}

TEST(CliInfo, CalibrationGroundTruthImageAndYaml) {
  testing::TempDir dir;
  const fs::path rec = write_recording(dir / "rec");
  auto r = run_cli("info " + q(rec / "calibration.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["type"], "calibration");
  EXPECT_NEAR(j["T_world_camera"]["rotation_deg"].get<double>(), 28.6479, 1e-3);
  r = run_cli("info " + q(rec / "ground_truth.json"));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("frames:"), std::string::npos);
  r = run_cli("info " + q(rec / "depth" / "000000.png") + " --json");
  j = json::parse(r.out);
  EXPECT_EQ(j["bit_depth"], 16);
  EXPECT_DOUBLE_EQ(j["nonzero_ratio"].get<double>(), 0.875);  // 65535 codes are not zero
  r = run_cli("info " + q(rec / "calibration.json"));
  EXPECT_NE(r.out.find("workspace:"), std::string::npos) << r.out;
}

TEST(CliInfo, HelpAndUsage) {
  const auto help = run_cli("info --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--json"), std::string::npos);
  EXPECT_EQ(run_cli("info").exit_code, 2);
  EXPECT_EQ(run_cli("info --max-frames 0 .").exit_code, 2);
}

// ---- bad input: one line naming the file, exit 2 ----------------------------------------------------------------

TEST(CliInfoBadInput, DamagedPointClouds) {
  testing::TempDir dir;
  PointCloud c;
  for (int i = 0; i < 100; ++i) c.push_back(Eigen::Vector3f(static_cast<float>(i), 0, 1));
  const std::string binary = format_pcd(c, PcdEncoding::kBinary);
  testing::write_file(dir / "cut.pcd", binary.substr(0, binary.size() - 7));
  expect_bad_input(run_cli("info " + q(dir / "cut.pcd")), "cut.pcd", "the header declares 100 points");
  std::string lying = format_pcd(c, PcdEncoding::kAscii);
  lying.replace(lying.find("POINTS 100"), 10, "POINTS 120");
  testing::write_file(dir / "lying.pcd", lying);
  expect_bad_input(run_cli("info " + q(dir / "lying.pcd")), "lying.pcd", "POINTS 120 != WIDTH x HEIGHT");
  std::string short_data = format_pcd(c, PcdEncoding::kAscii);
  short_data.replace(short_data.find("WIDTH 100"), 9, "WIDTH 120");
  short_data.replace(short_data.find("POINTS 100"), 10, "POINTS 120");
  testing::write_file(dir / "short.pcd", short_data);
  expect_bad_input(run_cli("info " + q(dir / "short.pcd")), "short.pcd", "has 100 points, the header declares 120");
  testing::write_file(dir / "garbage.ply", std::string("\x00\x01\x02 garbage", 11));
  expect_bad_input(run_cli("info " + q(dir / "garbage.ply")), "garbage.ply", "not a PLY file");
  testing::write_file(dir / "empty.pcd", "");
  expect_bad_input(run_cli("info " + q(dir / "empty.pcd")), "empty.pcd", "empty file");
}

TEST(CliInfoBadInput, DamagedRecordings) {
  testing::TempDir dir;
  const fs::path rec = write_recording(dir / "rec");
  // 8-bit depth.
  write_gray_png(rec / "depth" / "000001.png", GrayImage(10, 8, 1));
  expect_bad_input(run_cli("info " + q(rec)), "depth/000001.png", "expected a 16-bit single-channel PNG for depth");
  // Truncated PNG.
  const std::string png = encode_png16(DepthImage(10, 8, 3));
  testing::write_file(rec / "depth" / "000001.png", png.substr(0, png.size() - 20));
  expect_bad_input(run_cli("info " + q(rec)), "depth/000001.png", "truncated PNG");
  // IR of another size.
  write_png16(rec / "depth" / "000001.png", DepthImage(10, 8, 3));
  write_png16(rec / "ir" / "000001.png", IrImage(9, 8, 3));
  expect_bad_input(run_cli("info " + q(rec)), "ir/000001.png", "image is 9x8 but its depth image is 10x8");
  fs::remove(rec / "ir" / "000001.png");
  // Depth of another size than the calibration.
  write_png16(rec / "depth" / "000001.png", DepthImage(12, 8, 3));
  expect_bad_input(run_cli("info " + q(rec)), "depth/000001.png", "calibration.json's camera is 10x8");
  write_png16(rec / "depth" / "000001.png", DepthImage(10, 8, 3));
  EXPECT_EQ(run_cli("info " + q(rec)).exit_code, 0);
  // Not a recording at all.
  fs::create_directories(dir / "empty");
  expect_bad_input(run_cli("info " + q(dir / "empty")), "empty", "not a recording");
  expect_bad_input(run_cli("info " + q(dir / "absent")), "absent", "does not exist");
}

TEST(CliInfoBadInput, DamagedCalibrations) {
  testing::TempDir dir;
  const fs::path rec = write_recording(dir / "rec");
  const fs::path file = rec / "calibration.json";
  json j = calibration_to_json(calibration(10, 8));
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& c) { c["camera"]["fx"] = nullptr; }, "camera.fx must be a number, got null"},
      {[](json& c) { c["camera"].erase("cy"); }, "missing field camera.cy"},
      {[](json& c) { c["T_world_camera"][0][0] = 0.9; }, "T_world_camera is not a rigid transform"},
      {[](json& c) { c["format"] = "something-else/1"; }, "unknown format"},
      {[](json& c) { c["depth_scale_m"] = -0.001; }, "depth_scale_m must be positive"},
  };
  for (const auto& [edit, problem] : cases) {
    json bad = j;
    edit(bad);
    testing::write_file(file, bad.dump(2));
    expect_bad_input(run_cli("info " + q(file)), "calibration.json", problem);
    expect_bad_input(run_cli("info " + q(rec)), "calibration.json", problem);
  }
  std::string text = j.dump(2);
  text.replace(text.find("\"fx\": 100.0"), 11, "\"fx\": NaN");
  testing::write_file(file, text);
  expect_bad_input(run_cli("info " + q(file)), "calibration.json", "not valid JSON");
}

// A saved reference model: its size on disk and what it was built from; a damaged one is named and refused.
TEST(CliInfo, SavedReferenceModelSizeAndWhatItWasBuiltFrom) {
  const fs::path& cell = testing::simulated_cell("--scenario camera-bump --variant x10 --seed 5");
  testing::TempDir dir;
  fs::copy(cell / "reference", dir / "reference", fs::copy_options::recursive);
  const fs::path model = dir / "reference" / "calibration.refmodel";
  fs::remove(model);
  ASSERT_EQ(run_cli("recalibrate --reference " + q(dir / "reference") + " --current " + q(cell / "current")).exit_code,
            0);
  ASSERT_TRUE(fs::exists(model));
  const auto r = run_cli("info " + q(model) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["type"], "reference_model");
  EXPECT_EQ(j["bytes"].get<std::uintmax_t>(), fs::file_size(model));
  EXPECT_GT(j["bytes"].get<std::uintmax_t>(), 1000000u);  // clouds, normals and patches of a 512x424 frame
  EXPECT_EQ(j["key"]["frames"].get<std::string>().size(), 16u);
  const auto text = run_cli("info " + q(model));
  EXPECT_NE(text.out.find(" MB ("), std::string::npos) << text.out;

  testing::write_file(model, "not a saved model");
  expect_bad_input(run_cli("info " + q(model)), model.string(), "not a saved reference model");
}

}  // namespace
}  // namespace recal
