// Redwood / Open3D RGB-D layout (Choi, Zhou, Koltun, CVPR 2015; Open3D's test data): depth/NNNNN.png (16-bit mm,
// 0 = no data), color/NNNNN.jpg registered to depth, rgbd.match ("depth/x.png color/x.jpg" per line),
// trajectory.log (per frame a line "id id id+1" and four rows of the 4x4 camera-to-world matrix) and an Open3D
// PinholeCameraIntrinsic JSON (width, height, intrinsic_matrix: K in column-major order).
#include <algorithm>
#include <cmath>
#include <map>

#include "import_common.hpp"
#include "json_fields.hpp"
#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"

namespace recal::io_detail {
namespace {

namespace fs = std::filesystem;

std::optional<int> numeric_stem(const fs::path& file) {
  const std::string stem = file.stem().string();
  if (stem.empty() || stem.size() > 9 || !std::all_of(stem.begin(), stem.end(), [](char c) {
        return c >= '0' && c <= '9';
      })) {
    return std::nullopt;
  }
  return std::stoi(stem);
}

std::map<int, Eigen::Matrix4d> read_log(const fs::path& file) {
  const std::vector<NumberLine> lines = read_table(file);
  if (lines.size() % 5 != 0) {
    throw Error(file.string(), "a .log trajectory has 5 lines per frame (\"id id n\" and 4 matrix rows); found " +
                                   std::to_string(lines.size()) + " lines");
  }
  std::map<int, Eigen::Matrix4d> poses;
  for (std::size_t b = 0; b < lines.size(); b += 5) {
    const NumberLine& head = lines[b];
    if (head.tokens.size() != 3) {
      throw Error(file.string(), "line " + std::to_string(head.line) + ": expected three frame numbers");
    }
    const double id = to_number(head.tokens[0], file, head.line);
    // Frame numbers are the (at most 9-digit) names of the depth files.
    if (id < 0 || id > 999999999 || id != std::floor(id)) {
      throw Error(file.string(), "line " + std::to_string(head.line) +
                                     ": frame id must be an integer in [0, 999999999] (a depth file's number)");
    }
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      const NumberLine& row = lines[b + 1 + static_cast<std::size_t>(r)];
      if (row.tokens.size() != 4) {
        throw Error(file.string(), "line " + std::to_string(row.line) + ": expected a matrix row of 4 numbers");
      }
      for (int c = 0; c < 4; ++c) M(r, c) = to_number(row.tokens[static_cast<std::size_t>(c)], file, row.line);
    }
    if (!poses.emplace(static_cast<int>(id), M).second) {
      throw Error(file.string(), "line " + std::to_string(head.line) + ": frame " + head.tokens[0] + " appears twice");
    }
  }
  return poses;
}

std::optional<fs::path> find_camera_json(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("camera", 0) == 0 && entry.path().extension() == ".json") found.push_back(entry.path());
  }
  std::sort(found.begin(), found.end());
  if (found.empty()) return std::nullopt;
  return found.front();
}

Intrinsics read_open3d_intrinsics(const fs::path& file) {
  const std::string context = file.string();
  const nlohmann::json j = read_json_file(file);
  require_object(j, "the camera", context);
  const int width = static_cast<int>(integer(require_field(j, "width", "width", context), "width", context, 1, 65536));
  const int height =
      static_cast<int>(integer(require_field(j, "height", "height", context), "height", context, 1, 65536));
  const nlohmann::json& m = require_field(j, "intrinsic_matrix", "intrinsic_matrix", context);
  if (!m.is_array() || m.size() != 9) throw Error(context, "intrinsic_matrix must hold 9 numbers");
  Eigen::Matrix3d K;
  for (int i = 0; i < 9; ++i) {
    // Column-major: Open3D stores Eigen's memory order.
    K(i % 3, i / 3) = finite_number(m[static_cast<std::size_t>(i)], "intrinsic_matrix[" + std::to_string(i) + "]",
                                    context);
  }
  return intrinsics_from_matrix(K, width, height, context + ": intrinsic_matrix");
}

}  // namespace

ImportResult import_redwood(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  ImportResult result;
  std::map<int, fs::path> depth_files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(input / "depth", ec)) {
    if (entry.path().extension() != ".png") continue;
    if (const auto number = numeric_stem(entry.path())) {
      if (!depth_files.emplace(*number, entry.path()).second) {
        throw Error(entry.path().string(), "another file in depth/ has the same frame number");
      }
    }
  }
  if (ec) throw Error((input / "depth").string(), "cannot list: " + ec.message());
  if (depth_files.empty()) throw Error((input / "depth").string(), "holds no numbered .png depth images");

  // Colour: rgbd.match pairs depth and colour files; without it, the same number in color/.
  std::map<std::string, fs::path> colour_of_depth;
  if (fs::exists(input / "rgbd.match", ec)) {
    for (const NumberLine& line : read_table(input / "rgbd.match")) {
      if (line.tokens.size() != 2) {
        throw Error((input / "rgbd.match").string(), "line " + std::to_string(line.line) +
                                                         ": expected \"depth-file colour-file\"");
      }
      colour_of_depth[fs::path(line.tokens[0]).filename().string()] = input / line.tokens[1];
    }
  }
  auto colour_file = [&](const fs::path& depth) -> std::optional<fs::path> {
    if (const auto it = colour_of_depth.find(depth.filename().string()); it != colour_of_depth.end()) return it->second;
    if (!colour_of_depth.empty()) return std::nullopt;
    for (const char* ext : {".jpg", ".png"}) {
      fs::path candidate = input / "color" / depth.filename();
      candidate.replace_extension(ext);
      if (fs::exists(candidate, ec)) return candidate;
    }
    return std::nullopt;
  };

  const DepthImage first = read_png16(depth_files.begin()->second, "depth");
  Calibration calibration;
  calibration.depth_noise = DepthNoiseModel::structured_light();  // a Kinect v1 / PrimeSense class sensor
  if (const auto camera = find_camera_json(input)) {
    calibration.camera = read_open3d_intrinsics(*camera);
    result.notes.push_back("intrinsics from " + camera->string());
    if (calibration.camera.width != first.width || calibration.camera.height != first.height) {
      throw Error(camera->string(), "describes a " + std::to_string(calibration.camera.width) + "x" +
                                        std::to_string(calibration.camera.height) + " camera but the depth images are " +
                                        std::to_string(first.width) + "x" + std::to_string(first.height));
    }
  } else {
    calibration.camera = pinhole(first.width, first.height, 525.0, 319.5, 239.5);
    result.notes.push_back("no camera_*.json: used the PrimeSense default fx = fy = 525, cx = 319.5, cy = 239.5");
  }
  calibration.depth_scale_m = 0.001;
  calibration.invalid_depth_values = {0};

  std::map<int, Eigen::Matrix4d> log;
  if (fs::exists(input / "trajectory.log", ec)) {
    log = read_log(input / "trajectory.log");
    result.notes.push_back("ground truth from trajectory.log (the reference trajectory of the scene; odometry.log, "
                           "an odometry estimate, is not used)");
  }
  const std::size_t n = frame_limit(depth_files.size(), options);
  GroundTruth truth;
  PoseRepair repair;
  std::vector<std::pair<int, fs::path>> chosen(depth_files.begin(), depth_files.end());
  chosen.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (const auto it = log.find(chosen[i].first); it != log.end()) {
      truth.frames.push_back({static_cast<int>(i),
                              repair(it->second, (input / "trajectory.log").string() + ": frame " +
                                                     std::to_string(chosen[i].first)),
                              std::nullopt, std::nullopt});
    }
  }
  if (const std::string note = repair.note(); !note.empty()) result.notes.push_back(note);
  anchor_to_first_truth(calibration, truth, result);
  apply_intrinsics_override(calibration, options, result);

  RecordingWriter writer(output, calibration);
  nlohmann::json sources = nlohmann::json::array();
  std::size_t with_colour = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Frame frame;
    frame.index = static_cast<int>(i);
    frame.depth = i == 0 ? first : read_next_depth(chosen[i].second, first);
    if (const auto colour = colour_file(chosen[i].second)) {
      ColorImage c = read_color_image(*colour);
      if (!c.same_size(frame.depth)) {
        throw Error(colour->string(), "colour image size differs from its depth image");
      }
      frame.color = std::move(c);
      ++with_colour;
    }
    writer.write_frame(frame);
    sources.push_back("depth/" + chosen[i].second.filename().string());
  }
  result.has_color = with_colour > 0;
  finish_import(writer, truth, result, "redwood", input, sources, n);
  return result;
}

}  // namespace recal::io_detail
