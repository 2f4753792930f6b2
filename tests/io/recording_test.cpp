#include <gtest/gtest.h>

#include <thread>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/recording.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

using testing::error_of;

Calibration small_calibration() {
  Calibration c;
  c.camera.width = 8;
  c.camera.height = 6;
  c.camera.fx = c.camera.fy = 10;
  c.camera.cx = 3.5;
  c.camera.cy = 2.5;
  return c;
}

Frame small_frame(int index, bool ir, bool color) {
  Frame f;
  f.index = index;
  f.timestamp_s = index ? 1305031102.175304 + index : 0.0;
  f.depth = DepthImage(8, 6, static_cast<std::uint16_t>(1000 + index));
  f.depth.at(0, 0) = 0;
  if (ir) f.ir = IrImage(8, 6, static_cast<std::uint16_t>(300 * index));
  if (color) f.color = ColorImage(8, 6, Rgb8{1, 2, static_cast<std::uint8_t>(index)});
  return f;
}

TEST(Recording, WriterAndReaderRoundTrip) {
  testing::TempDir dir;
  const fs::path rec = dir / "rec";
  RecordingWriter writer(rec, small_calibration());
  for (int i : {0, 1, 2, 7}) writer.write_frame(small_frame(i, true, i != 2));
  GroundTruth truth;
  truth.frames.push_back({0, make_pose_rpy(0.1, 0.2, 0.3, Eigen::Vector3d(1, 2, 3)), std::nullopt, std::nullopt});
  FrameTruth second{7, Eigen::Isometry3d::Identity(), make_pose_rpy(0, 0, 0.5, Eigen::Vector3d(0, 0, 1)),
                    writer.write_mask(7, GrayImage(8, 6, 255))};
  truth.frames.push_back(second);
  truth.scenario = {{"name", "bump"}, {"seed", 42}};
  writer.write_ground_truth(truth);

  RecordingReader reader(rec);
  EXPECT_EQ(reader.frame_indices(), (std::vector<int>{0, 1, 2, 7}));
  EXPECT_TRUE(reader.has_ir());
  EXPECT_TRUE(reader.has_color());
  EXPECT_EQ(reader.calibration().camera, small_calibration().camera);
  for (int i : reader.frame_indices()) {
    const Frame f = reader.read_frame(i);
    const Frame expected = small_frame(i, true, i != 2);
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.timestamp_s, expected.timestamp_s);
    EXPECT_EQ(f.depth.pixels, expected.depth.pixels);
    ASSERT_TRUE(f.ir);
    EXPECT_EQ(f.ir->pixels, expected.ir->pixels);
    EXPECT_EQ(f.color.has_value(), i != 2);
    if (f.color) {
      EXPECT_EQ(f.color->pixels, expected.color->pixels);
    }
  }
  const auto gt = reader.ground_truth();
  ASSERT_TRUE(gt);
  ASSERT_EQ(gt->frames.size(), 2u);
  EXPECT_EQ(gt->find(0)->T_world_camera.matrix(), truth.frames[0].T_world_camera.matrix());
  EXPECT_EQ(gt->find(7)->T_world_bench->matrix(), second.T_world_bench->matrix());
  EXPECT_EQ(*gt->find(7)->people_mask, "masks/000007.png");
  EXPECT_EQ(read_gray_png(rec / *gt->find(7)->people_mask).pixels[0], 255);
  EXPECT_EQ(gt->find(3), nullptr);
  EXPECT_EQ(gt->scenario["name"], "bump");
  EXPECT_THROW(reader.read_frame(3), Error);
}

TEST(Recording, ReadersMayShareOneRecordingAcrossThreads) {
  testing::TempDir dir;
  RecordingWriter writer(dir / "rec", small_calibration());
  for (int i = 0; i < 8; ++i) writer.write_frame(small_frame(i, true, false));
  const RecordingReader reader(dir / "rec");
  std::vector<std::thread> threads;
  std::atomic<int> bad{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 8; ++k) {
        const int i = (k + t) % 8;
        if (reader.read_frame(i).depth.pixels[5] != 1000 + i) ++bad;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(bad.load(), 0);
}

TEST(Recording, RefreshFindsFramesOfAGrowingRecording) {
  testing::TempDir dir;
  RecordingWriter writer(dir / "rec", small_calibration());
  writer.write_frame(small_frame(0, false, false));
  RecordingReader reader(dir / "rec");
  EXPECT_EQ(reader.frame_count(), 1u);
  EXPECT_FALSE(reader.has_ir());
  EXPECT_FALSE(reader.ground_truth());
  writer.write_frame(small_frame(1, false, false));
  writer.write_frame(small_frame(2, false, false));
  EXPECT_EQ(reader.refresh(), 2u);
  EXPECT_EQ(reader.read_frame(2).timestamp_s, small_frame(2, false, false).timestamp_s);
}

// A frame caught while another program writes it: depth there, IR not yet; IR half written. Damage of another kind
// is read_frame's to report.
TEST(Recording, FrameStatusTellsAFrameStillBeingWritten) {
  testing::TempDir dir;
  RecordingWriter writer(dir / "rec", small_calibration());
  writer.write_frame(small_frame(0, true, false));
  write_png16(dir / "rec" / "depth" / "000001.png", small_frame(1, false, false).depth);
  RecordingReader reader(dir / "rec");
  EXPECT_TRUE(reader.frame_status(0, true).complete);

  const FrameStatus no_ir = reader.frame_status(1, true);
  EXPECT_FALSE(no_ir.complete);
  EXPECT_TRUE(no_ir.missing_ir);
  EXPECT_EQ(no_ir.reason, (dir / "rec" / "ir" / "000001.png").string() +
                              ": the frame's depth image is there, its IR image is not");
  EXPECT_TRUE(reader.frame_status(1, false).complete);

  const std::string ir = encode_png16(*small_frame(1, true, false).ir);
  testing::write_file(dir / "rec" / "ir" / "000001.png", ir.substr(0, ir.size() / 2));
  const FrameStatus half_ir = reader.frame_status(1, true);
  EXPECT_FALSE(half_ir.complete);
  EXPECT_FALSE(half_ir.missing_ir);
  EXPECT_EQ(half_ir.reason.rfind((dir / "rec" / "ir" / "000001.png").string() + ": truncated PNG", 0), 0u)
      << half_ir.reason;
  testing::write_file(dir / "rec" / "ir" / "000001.png", ir);
  EXPECT_TRUE(reader.frame_status(1, true).complete);

  std::string depth = encode_png16(small_frame(1, false, false).depth);
  depth[depth.size() / 2] = static_cast<char>(depth[depth.size() / 2] ^ 0x5a);
  testing::write_file(dir / "rec" / "depth" / "000001.png", depth);
  EXPECT_TRUE(reader.frame_status(1, true).complete);
  EXPECT_NE(error_of([&] { reader.read_frame(1); }).find("CRC mismatch"), std::string::npos);
}

// A folder of frames written by another program may have no calibration.json; a reader given the camera reads it.
TEST(Recording, AFolderWithoutCalibrationReadsWithTheFallback) {
  testing::TempDir dir;
  RecordingWriter writer(dir / "rec", small_calibration());
  writer.write_frame(small_frame(0, false, false));
  Calibration other = small_calibration();
  other.depth_scale_m = 0.0002;
  EXPECT_TRUE(RecordingReader(dir / "rec", other).own_calibration());
  EXPECT_EQ(RecordingReader(dir / "rec", other).calibration().depth_scale_m, 0.001);

  fs::remove(dir / "rec" / "calibration.json");
  EXPECT_NE(error_of([&] { RecordingReader reader(dir / "rec"); }).find("calibration.json is missing"),
            std::string::npos);
  const RecordingReader reader(dir / "rec", other);
  EXPECT_FALSE(reader.own_calibration());
  EXPECT_EQ(reader.calibration().depth_scale_m, 0.0002);
  EXPECT_EQ(reader.read_frame(0).depth.pixels, small_frame(0, false, false).depth.pixels);
}

TEST(Recording, FrameFileNames) {
  EXPECT_EQ(frame_file_name(0), "000000.png");
  EXPECT_EQ(frame_file_name(42), "000042.png");
  EXPECT_EQ(frame_file_name(1234567), "1234567.png");
  EXPECT_THROW(frame_file_name(-1), Error);
}

TEST(RecordingWriter, RejectsFramesThatDoNotFitTheCamera) {
  testing::TempDir dir;
  RecordingWriter writer(dir / "rec", small_calibration());
  Frame wrong = small_frame(0, false, false);
  wrong.depth = DepthImage(9, 6);
  EXPECT_THROW(writer.write_frame(wrong), Error);
  Frame wrong_ir = small_frame(0, true, false);
  wrong_ir.ir = IrImage(8, 5);
  EXPECT_THROW(writer.write_frame(wrong_ir), Error);
  Calibration bad = small_calibration();
  bad.camera.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RecordingWriter(dir / "other", bad), Error);
}

// ---- bad recordings ---------------------------------------------------------------------------------------------

class BadRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    RecordingWriter writer(rec_, small_calibration());
    writer.write_frame(small_frame(0, true, true));
    writer.write_frame(small_frame(1, true, true));
  }
  std::string open_and_read_all() {
    return error_of([&] {
      RecordingReader reader(rec_);
      for (int i : reader.frame_indices()) reader.read_frame(i);
      reader.ground_truth();
    });
  }
  testing::TempDir dir_;
  fs::path rec_ = dir_ / "rec";
};

TEST_F(BadRecording, MissingPiecesAreNamed) {
  EXPECT_NE(error_of([&] { RecordingReader r(dir_ / "nowhere"); }).find("recording does not exist"),
            std::string::npos);
  testing::write_file(dir_ / "file", "x");
  EXPECT_NE(error_of([&] { RecordingReader r(dir_ / "file"); }).find("a recording is a directory"),
            std::string::npos);
  fs::remove_all(rec_ / "depth");
  EXPECT_NE(open_and_read_all().find("the depth/ folder is missing"), std::string::npos);
  fs::remove(rec_ / "calibration.json");
  EXPECT_NE(open_and_read_all().find("calibration.json is missing"), std::string::npos);
}

TEST_F(BadRecording, EightBitDepthIsRejected) {
  write_gray_png(rec_ / "depth" / "000001.png", GrayImage(8, 6, 3));
  const std::string message = open_and_read_all();
  EXPECT_NE(message.find("depth/000001.png"), std::string::npos) << message;
  EXPECT_NE(message.find("expected a 16-bit single-channel PNG for depth, got 8-bit grey"), std::string::npos);
}

TEST_F(BadRecording, SizeMismatchesAreRejected) {
  write_png16(rec_ / "ir" / "000001.png", IrImage(8, 5));
  std::string message = open_and_read_all();
  EXPECT_NE(message.find("ir/000001.png: image is 8x5 but its depth image is 8x6"), std::string::npos) << message;
  write_png16(rec_ / "ir" / "000001.png", IrImage(8, 6));
  write_png16(rec_ / "depth" / "000000.png", DepthImage(6, 8));
  message = open_and_read_all();
  EXPECT_NE(message.find("depth/000000.png: image is 6x8 but calibration.json's camera is 8x6"), std::string::npos)
      << message;
}

TEST_F(BadRecording, CorruptFilesAreRejected) {
  const std::string png = testing::read_file(rec_ / "color" / "000001.png");
  testing::write_file(rec_ / "color" / "000001.png", png.substr(0, png.size() / 2));
  EXPECT_NE(open_and_read_all().find("color/000001.png: truncated PNG"), std::string::npos);
  fs::remove(rec_ / "color" / "000001.png");
  EXPECT_EQ(open_and_read_all(), "");  // colour is optional per frame
  testing::write_file(rec_ / "calibration.json", "{\"format\": \"recal-calibration/1\"");
  EXPECT_NE(open_and_read_all().find("calibration.json: not valid JSON"), std::string::npos);
}

TEST_F(BadRecording, BadGroundTruthIsRejected) {
  const std::pair<std::string, const char*> cases[] = {
      {R"({"format": "recal-ground-truth/9", "frames": []})", "unknown format"},
      {R"({"format": "recal-ground-truth/1"})", "missing field frames"},
      {R"({"format": "recal-ground-truth/1", "frames": [{"index": 0}]})", "missing field frames[0].T_world_camera"},
      {R"({"format": "recal-ground-truth/1", "frames": [{"index": 0,
          "T_world_camera": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})",
       "frames[0].T_world_camera is not a rigid transform"},
      {R"({"format": "recal-ground-truth/1", "frames": [
          {"index": 1, "T_world_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
          {"index": 1, "T_world_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})",
       "frames[1].index repeats frame 1"},
  };
  for (const auto& [text, expected] : cases) {
    testing::write_file(rec_ / "ground_truth.json", text);
    const std::string message = open_and_read_all();
    EXPECT_NE(message.find("ground_truth.json: "), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST_F(BadRecording, BadTimestampsAreRejected) {
  testing::write_file(rec_ / "timestamps.csv", "index,timestamp_s\n0,1.5\n1;2\n");
  EXPECT_NE(error_of([&] { RecordingReader r(rec_); }).find("timestamps.csv: line 3"), std::string::npos);
}

}  // namespace
}  // namespace recal
