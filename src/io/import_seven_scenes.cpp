// Microsoft 7-Scenes (Shotton et al., CVPR 2013) and the 3DMatch RGB-D layout: frame-XXXXXX.depth.png (16-bit mm,
// 65535 or 0 = no data), frame-XXXXXX.color.png (not registered to depth in raw 7-Scenes), frame-XXXXXX.pose.txt
// (4x4 camera to world, KinectFusion tracking, written with ~1e-4 orthogonality error) and camera-intrinsics.txt (K).
#include <algorithm>
#include <cctype>
#include <string_view>

#include "import_common.hpp"
#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"

namespace recal::io_detail {
namespace {

namespace fs = std::filesystem;

struct SceneFrame {
  int number = 0;
  fs::path depth, pose;
};

// The digits of a name "frame-<1 to 9 digits>.depth.png" (the frame number as the dataset spells it, leading zeros
// included), or empty for any other name.
std::string_view depth_frame_digits(std::string_view name) {
  constexpr std::string_view kPrefix = "frame-", kSuffix = ".depth.png";
  if (name.size() <= kPrefix.size() + kSuffix.size() || name.substr(0, kPrefix.size()) != kPrefix ||
      name.substr(name.size() - kSuffix.size()) != kSuffix) {
    return {};
  }
  const std::string_view digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  const bool all_digits = std::all_of(digits.begin(), digits.end(),
                                      [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
  return all_digits && digits.size() <= 9 ? digits : std::string_view{};
}

std::vector<SceneFrame> list_scene_frames(const fs::path& folder) {
  std::vector<SceneFrame> frames;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string digits(depth_frame_digits(name));
    if (digits.empty()) continue;
    SceneFrame f;
    f.number = std::stoi(digits);
    f.depth = entry.path();
    f.pose = folder / ("frame-" + digits + ".pose.txt");
    frames.push_back(f);
  }
  std::sort(frames.begin(), frames.end(), [](const SceneFrame& a, const SceneFrame& b) { return a.number < b.number; });
  return frames;
}

Eigen::Matrix4d read_matrix4(const fs::path& file) {
  const std::vector<double> values = read_numbers(file);
  if (values.size() != 16) {
    throw Error(file.string(), "expected a 4x4 matrix (16 numbers), found " + std::to_string(values.size()));
  }
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = values[static_cast<std::size_t>(i)];
  return M;
}

}  // namespace

fs::path seven_scenes_frame_folder(const fs::path& input) {
  std::error_code ec;
  if (!fs::is_directory(input, ec)) return {};
  if (!list_scene_frames(input).empty()) return input;
  fs::path found;
  for (const auto& entry : fs::directory_iterator(input, ec)) {
    if (entry.is_directory() && !list_scene_frames(entry.path()).empty()) {
      if (!found.empty()) return {};  // several sequences: the user must pick one
      found = entry.path();
    }
  }
  return found;
}

ImportResult import_seven_scenes(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  ImportResult result;
  const fs::path folder = seven_scenes_frame_folder(input);
  if (folder.empty()) {
    throw Error(input.string(), "no frame-XXXXXX.depth.png here or in exactly one subfolder");
  }
  const std::vector<SceneFrame> frames = list_scene_frames(folder);
  const std::size_t n = frame_limit(frames.size(), options);
  const DepthImage first = read_png16(frames[0].depth, "depth");

  Calibration calibration;
  calibration.depth_noise = DepthNoiseModel::structured_light();  // a Kinect v1 / PrimeSense class sensor
  std::error_code ec;
  fs::path intrinsics = folder / "camera-intrinsics.txt";
  if (!fs::exists(intrinsics, ec)) intrinsics = folder.parent_path() / "camera-intrinsics.txt";
  if (fs::exists(intrinsics, ec)) {
    calibration.camera = read_camera_matrix_text(intrinsics, first.width, first.height);
    result.notes.push_back("intrinsics from " + intrinsics.string() + " (no distortion given)");
  } else {
    calibration.camera = pinhole(first.width, first.height, 585.0, 320.0, 240.0);
    result.notes.push_back("no camera-intrinsics.txt: used 7-Scenes' approximate depth intrinsics fx = fy = 585, "
                           "cx = 320, cy = 240");
  }
  calibration.depth_scale_m = 0.001;
  calibration.invalid_depth_values = {0, 65535};
  result.notes.push_back("colour images were not imported: raw 7-Scenes colour is not registered to depth");

  GroundTruth truth;
  PoseRepair repair;
  for (std::size_t i = 0; i < n; ++i) {
    if (fs::exists(frames[i].pose, ec)) {
      truth.frames.push_back({static_cast<int>(i), repair(read_matrix4(frames[i].pose), frames[i].pose.string()),
                              std::nullopt, std::nullopt});
    }
  }
  if (const std::string note = repair.note(); !note.empty()) result.notes.push_back(note);
  anchor_to_first_truth(calibration, truth, result,
                        "KinectFusion pose (7-Scenes poses come from tracking, not motion capture)");
  apply_intrinsics_override(calibration, options, result);

  RecordingWriter writer(output, calibration);
  nlohmann::json sources = nlohmann::json::array();
  for (std::size_t i = 0; i < n; ++i) {
    Frame frame;
    frame.index = static_cast<int>(i);
    frame.depth = i == 0 ? first : read_next_depth(frames[i].depth, first);
    writer.write_frame(frame);
    sources.push_back(frames[i].depth.filename().string());
  }
  finish_import(writer, truth, result, "7scenes", input, sources, n);
  return result;
}

}  // namespace recal::io_detail
