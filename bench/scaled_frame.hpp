#pragma once
// The shared Azure Kinect frame (640x576 NFOV unbinned, ../shared/data/azure_kinect_pyk4a_recording) at another
// camera size, and the same frame re-seen from a bumped camera: how recal's cost and accuracy grow with the sensor.
//
// Resampling is nearest neighbour along each axis on its own (pixel u' of the new image shows pixel
// floor((u' + 0.5) w / w') of the original), and the intrinsics follow it (f' = f w' / w, c' = (c + 0.5) w' / w -
// 0.5, the lens's normalised distortion unchanged), so every size sees the same scene through the same field of
// view; only the pixels per degree differ. The current frame is the resampled frame re-seen (sim/reseen_frame.hpp)
// from the 5 cm / 3 deg camera bump below, with fresh sensor noise: each size has exact ground truth for the same
// motion.
//
// Frames: T_reference_current maps the bumped camera into the original one [m].

#include <Eigen/Geometry>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <unistd.h>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/reseen_frame.hpp"

namespace recal::bench {

/// The bump every size is re-seen from: 4.9 cm and 3.0 deg in the camera's axes (the test suite's frame without IR).
inline Eigen::Isometry3d azure_bump() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(deg_to_rad(2.6), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(deg_to_rad(1.5), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.03, 0.025);
  return T;
}

inline std::filesystem::path shared_data_root() {
  const char* env = std::getenv("RECAL_SHARED_DATA");
  return std::filesystem::path(env ? env : RECAL_SHARED_DATA_DEFAULT);
}

struct AzureFrame {
  Calibration calibration;
  Frame frame;
};

/// The recording's first frame and calibration; unset when the shared data is missing.
inline std::optional<AzureFrame> read_azure_frame() {
  const std::filesystem::path mkv = shared_data_root() / "azure_kinect_pyk4a_recording" / "recording.mkv";
  std::error_code ec;
  if (!std::filesystem::exists(mkv, ec)) return std::nullopt;
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("recal_bench_azure_" + std::to_string(::getpid()));
  std::filesystem::remove_all(scratch, ec);
  ImportOptions options;
  options.format = DatasetFormat::kAzureMkv;
  options.max_frames = 1;
  import_dataset(mkv, scratch, options);
  AzureFrame azure;
  {
    const RecordingReader recording(scratch);
    azure.calibration = recording.calibration();
    azure.frame = recording.read_frame(recording.frame_indices().front());
  }
  std::filesystem::remove_all(scratch, ec);
  return azure;
}

template <class Pixel>
Image<Pixel> resample_nearest(const Image<Pixel>& image, int width, int height) {
  Image<Pixel> out(width, height);
  for (int v = 0; v < height; ++v) {
    const int sv = static_cast<int>((static_cast<long>(v) * 2 + 1) * image.height / (2L * height));
    for (int u = 0; u < width; ++u) {
      const int su = static_cast<int>((static_cast<long>(u) * 2 + 1) * image.width / (2L * width));
      out.at(u, v) = image.at(su, sv);
    }
  }
  return out;
}

/// `azure` seen by a camera of width x height pixels with the same field of view.
inline AzureFrame resampled(const AzureFrame& azure, int width, int height) {
  AzureFrame out;
  out.calibration = azure.calibration;
  Intrinsics& k = out.calibration.camera;
  const double sx = static_cast<double>(width) / k.width, sy = static_cast<double>(height) / k.height;
  k.fx *= sx;
  k.fy *= sy;
  k.cx = (k.cx + 0.5) * sx - 0.5;
  k.cy = (k.cy + 0.5) * sy - 0.5;
  k.width = width;
  k.height = height;
  out.frame = azure.frame;
  out.frame.depth = resample_nearest(azure.frame.depth, width, height);
  if (azure.frame.ir) out.frame.ir = resample_nearest(*azure.frame.ir, width, height);
  return out;
}

struct ScaledPair {
  AzureFrame reference;
  Frame current;
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
};

/// `seed` draws the current frame's sensor noise.
inline ScaledPair scaled_pair(const AzureFrame& azure, int width, int height, std::uint64_t seed = 1) {
  ScaledPair pair;
  pair.reference = resampled(azure, width, height);
  pair.T_reference_current = azure_bump();
  sim::ReseenOptions warp;
  warp.seed = seed;
  pair.current = sim::reseen_frame(pair.reference.frame, pair.reference.calibration, pair.T_reference_current, warp);
  return pair;
}

}  // namespace recal::bench
