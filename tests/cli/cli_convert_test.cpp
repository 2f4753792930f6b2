#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "recal/io/image_io.hpp"
#include "recal/io/recording.hpp"
#include "cli_expect.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;

// The hidden staging folders of imports in `dir` (".<name>.importing.<pid>.<n>").
std::vector<fs::path> staging_folders(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().find(".importing.") != std::string::npos) found.push_back(entry.path());
  }
  return found;
}

TEST(CliConvert, AzureKinectRecordingToRecordingV1) {
  RECAL_SHARED_DATA_OR_SKIP(mkv, "azure_kinect_pyk4a_recording/recording.mkv");
  testing::TempDir dir;
  const auto r = run_cli("convert " + q(mkv) + " " + q(dir / "rec") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["format"], "azure-mkv");
  EXPECT_EQ(j["frames"], 1);
  EXPECT_EQ(j["has_ir"], true);
  EXPECT_EQ(j["camera"]["width"], 640);
  EXPECT_EQ(j["camera"]["height"], 576);
  // An Azure recording has no pose in the cell and no bench box: said on stderr with the command that sets them.
  EXPECT_NE(r.err.find("T_world_camera is the identity"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no workspace_world"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("set them with: recal calibration set " + (dir / "rec").string() + " --translation"),
            std::string::npos)
      << r.err;
  const RecordingReader rec(dir / "rec");
  EXPECT_TRUE(rec.read_frame(0).ir);
  const auto info = run_cli("info " + q(dir / "rec") + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(json::parse(info.out)["has_ir"], true);
}

TEST(CliConvert, EveryRealDatasetConverts) {
  RECAL_SHARED_DATA_OR_SKIP(root, "");
  testing::TempDir dir;
  struct Case {
    const char* path;
    const char* format;
    int frames;
  };
  const Case cases[] = {
      {"tum_fr1_xyz_dvo_pairs/case_1", "tum-pair", 2},
      {"7scenes_tsdf_fusion_sample", "7scenes", 3},
      {"open3d_redwood_livingroom1_sample", "redwood", 3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    if (!fs::exists(root / c.path)) {
      if (testing::in_ci()) FAIL() << "missing " << c.path;
      continue;
    }
    const fs::path out = dir / c.format;
    const auto r = run_cli("convert " + q(root / c.path) + " " + q(out) + " --max-frames 3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("converted ") + c.format), std::string::npos) << r.out;
    EXPECT_EQ(static_cast<int>(RecordingReader(out).frame_count()), c.frames);
    EXPECT_TRUE(RecordingReader(out).ground_truth());
    // The pose comes from the dataset's ground truth; only the bench box is missing.
    EXPECT_EQ(r.err.find("identity"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no workspace_world (the bench's box); set it with: recal calibration set"),
              std::string::npos)
        << r.err;
  }
}

TEST(CliConvert, IntrinsicsFromIaiKinect2) {
  RECAL_SHARED_DATA_OR_SKIP(yaml, "kinect2_calib_iai_kinect2/196605135147/calib_ir.yaml");
  testing::TempDir dir;
  // A Kinect v2 sequence in the 7-Scenes layout, written by the test.
  fs::create_directories(dir / "k2");
  for (int i = 0; i < 2; ++i) {
    const std::string name = "frame-00000" + std::to_string(i);
    write_png16(dir / "k2" / (name + ".depth.png"), DepthImage(512, 424, 1200));
    testing::write_file(dir / "k2" / (name + ".pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  }
  const auto r = run_cli("convert " + q(dir / "k2") + " " + q(dir / "rec") + " --intrinsics " + q(yaml) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RecordingReader rec(dir / "rec");
  EXPECT_NEAR(rec.calibration().camera.fx, 366.948, 1e-3);
  EXPECT_NEAR(rec.calibration().camera.distortion.k1, 0.09656, 1e-5);
  EXPECT_EQ(rec.calibration().depth_scale_m, 0.001);
}

TEST(CliConvert, UsageErrors) {
  testing::TempDir dir;
  EXPECT_EQ(run_cli("convert").exit_code, 2);
  EXPECT_EQ(run_cli("convert a").exit_code, 2);
  EXPECT_EQ(run_cli("convert a b --format bag").exit_code, 2);
  EXPECT_EQ(run_cli("convert a b --max-frames 0").exit_code, 2);
  const auto help = run_cli("convert --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--intrinsics"), std::string::npos);
  EXPECT_NE(help.out.find("set them with `recal calibration set`"), std::string::npos) << help.out;
}

TEST(CliConvertBadInput, OneLineNamingTheFile) {
  testing::TempDir dir;
  expect_bad_input(run_cli("convert " + q(dir / "absent") + " " + q(dir / "out")), "absent", "does not exist");
  testing::write_file(dir / "garbage.mkv", std::string(4000, 'g'));
  expect_bad_input(run_cli("convert " + q(dir / "garbage.mkv") + " " + q(dir / "out")), "garbage.mkv",
                   "cannot open as a Matroska recording");
  // A TUM pair whose depth is 8-bit.
  fs::create_directories(dir / "pair");
  write_gray_png(dir / "pair/dep_prev.png", GrayImage(4, 4, 1));
  write_png16(dir / "pair/dep_curr.png", DepthImage(4, 4, 1));
  expect_bad_input(run_cli("convert " + q(dir / "pair") + " " + q(dir / "out")), "dep_prev.png",
                   "expected a 16-bit");
  // Depth images of different sizes.
  write_png16(dir / "pair/dep_prev.png", DepthImage(4, 5, 1));
  expect_bad_input(run_cli("convert " + q(dir / "pair") + " " + q(dir / "out")), "dep_curr.png", "differ in size");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A broken intrinsics file.
  testing::write_file(dir / "calib_ir.yaml", "%YAML:1.0\nfoo: 1\n");
  expect_bad_input(run_cli("convert " + q(dir / "pair") + " " + q(dir / "out") + " --intrinsics " +
                           q(dir / "calib_ir.yaml")),
                   "calib_ir.yaml", "missing field cameraMatrix");
  // An output that holds something already.
  testing::write_file(dir / "full/x", "x");
  write_png16(dir / "pair/dep_prev.png", DepthImage(4, 4, 1));
  expect_bad_input(run_cli("convert " + q(dir / "pair") + " " + q(dir / "full")), "full", "not an empty directory");
}

// A killed import runs no code, so nothing can remove its staging folder at once: the next import into the same
// folder does (the dead import's lock on it is gone), and says so.
TEST(CliConvert, AnImportKilledMidwayLeavesNothingBehindOnceTheNextImportRuns) {
  testing::TempDir dir;
  // A 7-Scenes sequence long enough to be caught in the middle of its import.
  fs::create_directories(dir / "seq");
  DepthImage depth(640, 480);
  for (int i = 0; i < 150; ++i) {
    for (std::size_t p = 0; p < depth.pixels.size(); ++p) {
      depth.pixels[p] = static_cast<std::uint16_t>(900 + (p * 7 + static_cast<std::size_t>(i)) % 700);
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06d", i);
    write_png16(dir / "seq" / (std::string(name) + ".depth.png"), depth);
    testing::write_file(dir / "seq" / (std::string(name) + ".pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  }
  fs::create_directories(dir / "cells");
  const fs::path output = dir / "cells" / "rec";
  testing::CliProcess import({"convert", (dir / "seq").string(), output.string()});
  // Killed once it has written a few frames.
  bool caught = false;
  for (int wait = 0; wait < 2000 && !caught; ++wait) {
    for (const fs::path& staging : staging_folders(dir / "cells")) {
      std::error_code ec;
      caught = caught || std::distance(fs::directory_iterator(staging / "depth", ec), fs::directory_iterator{}) >= 3;
    }
    if (!caught) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const testing::CliResult killed = import.finish(SIGKILL);
  ASSERT_TRUE(caught) << "the import ended before it could be interrupted";
  ASSERT_TRUE(killed.signaled);
  const std::vector<fs::path> left = staging_folders(dir / "cells");
  ASSERT_EQ(left.size(), 1u);
  EXPECT_FALSE(fs::exists(output));

  const auto r = run_cli("convert " + q(dir / "seq") + " " + q(dir / "cells" / "other") + " --max-frames 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("removed " + left.front().string() + ", left behind by an import that was interrupted"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(staging_folders(dir / "cells").empty());
  EXPECT_FALSE(fs::exists(output));
  EXPECT_EQ(RecordingReader(dir / "cells" / "other").frame_count(), 2u);
}

TEST(CliConvertBadInput, TruncatedMkv) {
  RECAL_SHARED_DATA_OR_SKIP(mkv, "azure_kinect_pyk4a_recording/recording.mkv");
  testing::TempDir dir;
  const std::string bytes = testing::read_file(mkv);
  testing::write_file(dir / "cut.mkv", bytes.substr(0, bytes.size() - 5000));
  expect_bad_input(run_cli("convert " + q(dir / "cut.mkv") + " " + q(dir / "out")), "cut.mkv", "truncated");
}

}  // namespace
}  // namespace recal
