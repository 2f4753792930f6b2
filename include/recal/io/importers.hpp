#pragma once
// Importers: public RGB-D and ToF datasets to recording format v1 (docs/FORMATS.md), for `recal convert`.
//
//   tum        TUM RGB-D sequence: rgb.txt, depth.txt, groundtruth.txt (timestamp tx ty tz qx qy qz qw, camera to
//              world); depth and colour associated by timestamp, ground truth interpolated to the depth timestamps;
//              depth scale 1/5000 m.
//   tum-pair   a two-frame TUM pair: dep_prev.png, dep_curr.png, img_*.png, pose_prev.txt, pose_curr.txt
//              (tx ty tz qx qy qz qw, camera to world) and kinect_params.txt (K) beside or above it.
//   7scenes    Microsoft 7-Scenes / 3DMatch: frame-XXXXXX.depth.png + frame-XXXXXX.pose.txt (4x4 camera to world)
//              and camera-intrinsics.txt (K); poses are re-orthonormalised (they are written with ~1e-4 error).
//   redwood    Redwood / Open3D: depth/*.png, color/*.jpg, trajectory.log (camera to world), camera_*.json.
//   azure-mkv  Azure Kinect recording (.mkv): the DEPTH and IR tracks (16-bit frames) and the factory calibration
//              (attached to the file, or calibration.json beside it) for the depth mode of the recording.
//
// Ground truth, where the dataset has it, goes to ground_truth.json; the recording's T_world_camera is the first
// frame's. Everything an importer assumed or repaired is listed in ImportResult::notes and in the ground truth's
// scenario. Errors in the input are recal::Error naming the file; the output is built in a temporary directory
// beside `output` and renamed into place only when complete.
//
// Thread-safety: functions are reentrant. The Azure importer routes FFmpeg's log messages into recal::log at debug
// level (FFmpeg's log callback is process-wide; it is installed once).

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "recal/core/intrinsics.hpp"

namespace recal {

enum class DatasetFormat { kAuto, kTum, kTumPair, kSevenScenes, kRedwood, kAzureMkv };

/// "auto", "tum", "tum-pair", "7scenes", "redwood", "azure-mkv".
std::string to_string(DatasetFormat format);
/// Inverse of to_string; throws recal::Error (kUsage) listing the known names.
DatasetFormat dataset_format_from_string(std::string_view name);

struct ImportOptions {
  DatasetFormat format = DatasetFormat::kAuto;
  std::optional<std::size_t> max_frames;  ///< import at most this many frames (the first ones)
  /// Replaces the dataset's camera model (it must have the size of the depth images), e.g. from calib_ir.yaml.
  std::optional<Intrinsics> intrinsics;
  std::filesystem::path intrinsics_file;  ///< where `intrinsics` came from, for messages (may be empty)
};

struct ImportResult {
  DatasetFormat format = DatasetFormat::kAuto;  ///< the format that was read (never kAuto)
  std::size_t frames = 0;
  bool has_ir = false;
  bool has_color = false;
  std::size_t frames_with_ground_truth = 0;
  Intrinsics camera;
  std::vector<std::string> notes;  ///< what was assumed or repaired, one sentence each
};

/// Tells the layout of `input` from the files it holds; throws recal::Error when it matches none.
DatasetFormat detect_dataset_format(const std::filesystem::path& input);

/// Converts `input` into a recording at `output`, which must not exist or be an empty directory.
ImportResult import_dataset(const std::filesystem::path& input, const std::filesystem::path& output,
                            const ImportOptions& options = {});

/// Intrinsics from an iai_kinect2 calibration (OpenCV FileStorage YAML: cameraMatrix, distortionCoefficients
/// k1 k2 p1 p2 k3 [k4 k5 k6]). The files hold no image size: calib_ir.yaml and calib_depth.yaml describe the
/// 512x424 IR/depth camera, calib_color.yaml the 1920x1080 colour camera; `width` and `height` override.
Intrinsics read_iai_kinect2_intrinsics(const std::filesystem::path& file, std::optional<int> width = std::nullopt,
                                       std::optional<int> height = std::nullopt);

/// A camera model for --intrinsics: an iai_kinect2 YAML (.yaml, .yml) or a recal calibration.json.
Intrinsics read_intrinsics_file(const std::filesystem::path& file);

/// Azure Kinect depth modes, as k4arecord names them in the K4A_DEPTH_MODE tag.
enum class AzureDepthMode { kNfov2x2Binned, kNfovUnbinned, kWfov2x2Binned, kWfovUnbinned, kPassiveIr };
/// "NFOV_2X2BINNED", "NFOV_UNBINNED", "WFOV_2X2BINNED", "WFOV_UNBINNED", "PASSIVE_IR".
AzureDepthMode azure_depth_mode_from_string(std::string_view name, const std::string& context);
/// Output size [px] of a depth mode: 320x288, 640x576, 512x512, 1024x1024, 1024x1024.
std::pair<int, int> azure_depth_mode_size(AzureDepthMode mode);

/// The depth camera's intrinsics in `mode` from an Azure Kinect factory calibration (the JSON k4arecord attaches:
/// CalibrationInformation.Cameras[Purpose = depth], Brown–Conrady parameters cx cy fx fy k1..k6 codx cody p2 p1
/// normalised to the sensor). Throws recal::Error naming `context` and the field.
Intrinsics azure_kinect_depth_intrinsics(const nlohmann::json& factory_calibration, AzureDepthMode mode,
                                         const std::string& context);

}  // namespace recal
