#include "input_fixtures.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/scenario.hpp"
#include "recal/sim/scenario_writer.hpp"
#include "support/test_data.hpp"

namespace recal::testing {

namespace fs = std::filesystem;

Calibration fixture_calibration() {
  Calibration c;
  c.camera.width = kFixtureWidth;
  c.camera.height = kFixtureHeight;
  c.camera.fx = c.camera.fy = 20;
  c.camera.cx = 7.5;
  c.camera.cy = 5.5;
  c.T_world_camera = make_pose_rpy(2.8, 0.1, -0.2, Eigen::Vector3d(0.2, -0.1, 1.3));
  c.workspace_world = AlignedBox{Eigen::Vector3d(-0.5, -0.5, 0), Eigen::Vector3d(0.5, 0.5, 0.4)};
  return c;
}

std::string calibration_text() {
  TempDir dir;
  write_calibration(dir / "calibration.json", fixture_calibration());
  return read_file(dir / "calibration.json");
}

DepthImage fixture_depth(int width, int height) {
  DepthImage depth(width, height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) depth.at(u, v) = static_cast<std::uint16_t>(1000 + 3 * u + 5 * v);
  }
  return depth;
}

PointCloud fixture_cloud() {
  PointCloud c;
  for (int i = 0; i < 20; ++i) {
    const float t = static_cast<float>(i);
    c.push_back({0.01f * t, 0.02f * static_cast<float>(i % 5), 1.0f + 0.001f * t});
    c.normals.emplace_back(0.0f, 0.0f, -1.0f);
  }
  return c;
}

std::string pcd_bytes() { return format_pcd(fixture_cloud(), PcdEncoding::kBinary); }
std::string ply_bytes() { return format_ply(fixture_cloud(), PlyEncoding::kBinaryLittleEndian); }
std::string png16_bytes() { return encode_png16(fixture_depth()); }

fs::path write_fixture_recording(const fs::path& dir) {
  RecordingWriter writer(dir, fixture_calibration());
  GroundTruth truth;
  for (int i = 0; i < 2; ++i) {
    Frame frame;
    frame.index = i;
    frame.depth = fixture_depth();
    frame.ir = IrImage(kFixtureWidth, kFixtureHeight, static_cast<std::uint16_t>(300 + i));
    writer.write_frame(frame);
    truth.frames.push_back({i, fixture_calibration().T_world_camera, std::nullopt, std::nullopt});
  }
  writer.write_ground_truth(truth);
  return dir;
}

fs::path write_simulated_scenario(const fs::path& dir) {
  static const sim::ScenarioResult scenario = sim::make_scenario("static");
  sim::write_scenario(scenario, dir);
  return dir;
}

std::string intrinsics_yaml() {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 366.9, 0, 243.0, 0, 364.8, 207.7, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << 0.0966, -0.283, 1.6e-4, -5.1e-4, 0.105);
  cv::FileStorage storage(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  storage << "cameraMatrix" << K << "distortionCoefficients" << D;
  return storage.releaseAndGetString();
}

namespace {

std::string matrix_text(const Eigen::Matrix4d& M) {
  std::string text;
  char buffer[64];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buffer, sizeof buffer, "%.9f%s", M(r, c), c == 3 ? "\n" : " ");
      text += buffer;
    }
  }
  return text;
}

}  // namespace

fs::path write_seven_scenes(const fs::path& dir) {
  fs::create_directories(dir);
  for (int i = 0; i < 2; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06d", i);
    write_png16(dir / (std::string(name) + ".depth.png"), fixture_depth());
    write_file(dir / (std::string(name) + ".pose.txt"),
               matrix_text(make_pose_rpy(0, 0, 0.1 * i, Eigen::Vector3d(0.1 * i, 0, 0)).matrix()));
  }
  write_file(dir / "camera-intrinsics.txt", "20 0 7.5\n0 20 5.5\n0 0 1\n");
  return dir;
}

fs::path write_tum(const fs::path& dir) {
  std::string depth_list = "# depth maps\n", rgb_list = "# colour images\n";
  fs::create_directories(dir / "depth");
  fs::create_directories(dir / "rgb");
  for (int i = 0; i < 2; ++i) {
    const std::string stamp = std::to_string(100 + i) + ".000000";
    write_png16(dir / "depth" / (stamp + ".png"), fixture_depth());
    ColorImage colour(kFixtureWidth, kFixtureHeight, Rgb8{10, 20, 30});
    write_color_png(dir / "rgb" / (stamp + ".png"), colour);
    depth_list += stamp + " depth/" + stamp + ".png\n";
    rgb_list += stamp + " rgb/" + stamp + ".png\n";
  }
  write_file(dir / "depth.txt", depth_list);
  write_file(dir / "rgb.txt", rgb_list);
  write_file(dir / "groundtruth.txt",
             "# timestamp tx ty tz qx qy qz qw\n99.99 0 0 1 0 0 0 1\n100.05 0.01 0 1 0 0 0 1\n101.05 0.02 0 1 0 0 0 1\n"
             "101.06 0.02 0 1 0 0 0 1\n");
  return dir;
}

fs::path write_redwood(const fs::path& dir) {
  std::string log;
  fs::create_directories(dir / "depth");
  for (int i = 0; i < 2; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%05d.png", i);
    write_png16(dir / "depth" / name, fixture_depth());
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", cv::Mat(kFixtureHeight, kFixtureWidth, CV_8UC3, cv::Scalar(40, 90, 200 - 50 * i)), jpeg);
    std::snprintf(name, sizeof name, "%05d.jpg", i);
    write_file(dir / "color" / name, std::string(jpeg.begin(), jpeg.end()));
    log += std::to_string(i) + " " + std::to_string(i) + " " + std::to_string(i + 1) + "\n" +
           matrix_text(make_pose_rpy(0, 0.05 * i, 0, Eigen::Vector3d(0, 0, 0.1 * i)).matrix());
  }
  write_file(dir / "trajectory.log", log);
  write_file(dir / "camera_intrinsic.json",
             R"({"width": 16, "height": 12, "intrinsic_matrix": [20, 0, 0, 0, 20, 0, 7.5, 5.5, 1]})");
  return dir;
}

std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture has no \"" << from << "\"";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

std::string cut(const std::string& bytes, long keep) {
  const long size = static_cast<long>(bytes.size());
  const long n = keep < 0 ? size + keep : keep;
  return bytes.substr(0, static_cast<std::size_t>(std::max(0L, std::min(n, size))));
}

}  // namespace recal::testing
