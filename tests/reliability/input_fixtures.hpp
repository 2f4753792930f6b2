#pragma once
// Small valid inputs of every format the CLI reads, written by recal's own writers, for the bad-input rows to
// damage one thing at a time.

#include <filesystem>
#include <string>

#include "recal/core/calibration.hpp"
#include "recal/core/image.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal::testing {

constexpr int kFixtureWidth = 16, kFixtureHeight = 12;

/// A 16x12 camera at a tilted pose, with a workspace box.
Calibration fixture_calibration();
/// calibration.json text of fixture_calibration().
std::string calibration_text();
/// A depth image of the fixture's size: a ramp around 1 m (units of 1 mm).
DepthImage fixture_depth(int width = kFixtureWidth, int height = kFixtureHeight);

/// A 20-point cloud with normals.
PointCloud fixture_cloud();
/// Its bytes as binary PCD / PLY.
std::string pcd_bytes();
std::string ply_bytes();
/// 16-bit PNG of fixture_depth().
std::string png16_bytes();

/// A recording of two frames (depth and IR) with ground truth; returns `dir`.
std::filesystem::path write_fixture_recording(const std::filesystem::path& dir);

/// The simulator's "static" scenario (the filled bench at 512x424, nothing moved) as `dir`/reference and
/// `dir`/current; rendered once per process. Returns `dir`.
std::filesystem::path write_simulated_scenario(const std::filesystem::path& dir);

/// calib_ir.yaml of an iai_kinect2 calibration (OpenCV FileStorage YAML).
std::string intrinsics_yaml();

/// A 7-Scenes sequence of two 16x12 frames with poses and camera-intrinsics.txt; returns `dir`.
std::filesystem::path write_seven_scenes(const std::filesystem::path& dir);
/// A TUM RGB-D sequence of two 16x12 frames (depth.txt, rgb.txt, groundtruth.txt); returns `dir`.
std::filesystem::path write_tum(const std::filesystem::path& dir);
/// A Redwood sequence of two 16x12 frames (depth/, color/*.jpg, trajectory.log, camera_intrinsic.json); returns
/// `dir`.
std::filesystem::path write_redwood(const std::filesystem::path& dir);

/// `text` with the first occurrence of `from` replaced by `to` (fails the test when absent).
std::string replaced(const std::string& text, const std::string& from, const std::string& to);
/// The first `keep` bytes (a negative `keep` drops that many from the end).
std::string cut(const std::string& bytes, long keep);

}  // namespace recal::testing
