// recal info PATH: what a recording, point cloud, calibration, ground truth, PNG image or iai_kinect2 YAML holds.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <iostream>

#include "cell_checks.hpp"
#include "commands.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/io/recording_statistics.hpp"
#include "recal/pipeline/reference_model_file.hpp"
#include "text_format.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct InfoOptions {
  std::string path;
  bool json = false;
  std::size_t max_frames = 0;  // 0 = all
};

std::string lower_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string percent(double ratio) { return fixed(100 * ratio, 1) + "%"; }

json pose_summary(const Eigen::Isometry3d& T) {
  return {{"matrix", pose_to_json(T)},
          {"translation_m", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"rotation_deg", rad_to_deg(rotation_angle_rad(T))}};
}

std::string pose_text(const Eigen::Isometry3d& T) {
  return "translation " + vector_text(T.translation()) + " m, rotation " + fixed(rad_to_deg(rotation_angle_rad(T)), 2) +
         " deg";
}

void print_rows(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::size_t width = 0;
  for (const auto& [key, value] : rows) width = std::max(width, key.size());
  for (const auto& [key, value] : rows) {
    std::cout << "  " << key << ":" << std::string(width + 2 - key.size(), ' ') << value << '\n';
  }
}

std::string codes_text(const std::vector<std::uint16_t>& codes) {
  std::string s;
  for (std::uint16_t c : codes) s += (s.empty() ? "" : " ") + std::to_string(c);
  return s.empty() ? "none" : s;
}

// The share of the recording's first frame inside the workspace, seen from where the frame was captured; empty
// without a workspace or a frame.
std::optional<double> first_frame_workspace_share(const RecordingReader& recording) {
  const Calibration& c = recording.calibration();
  if (!c.workspace_world || recording.frame_count() == 0) return std::nullopt;
  return workspace_share(recording.read_frame(recording.frame_indices().front()), c, capture_pose(c),
                         *c.workspace_world);
}

void calibration_rows(const Calibration& c, std::vector<std::pair<std::string, std::string>>& rows,
                      const std::optional<double>& workspace_share = std::nullopt) {
  rows.emplace_back("camera", describe_camera(c.camera));
  rows.emplace_back("depth scale", fixed(c.depth_scale_m * 1000, 4) + " mm per unit; invalid codes " +
                                       codes_text(c.invalid_depth_values));
  if (c.depth_range_m) {
    rows.emplace_back("sensor range", fixed(c.depth_range_m->first, 3) + " .. " + fixed(c.depth_range_m->second, 3) + " m");
  }
  rows.emplace_back("T_world_camera", pose_text(c.T_world_camera));
  if (c.workspace_world) {
    std::string share;
    if (workspace_share) {
      share = ", holds " + percent(*workspace_share) + " of the first frame's valid points" +
              (*workspace_share < kMinWorkspaceShare ? " (too few: see recal calibration set --help)" : "");
    }
    rows.emplace_back("workspace", "min " + vector_text(c.workspace_world->min) + " max " +
                                       vector_text(c.workspace_world->max) + " m (world)" + share);
  }
  if (c.keypoint_detector) rows.emplace_back("keypoint detector", *c.keypoint_detector);
}

int info_recording(const fs::path& path, const InfoOptions& options) {
  const RecordingReader recording(path);
  const Calibration& c = recording.calibration();
  std::optional<std::size_t> limit;
  if (options.max_frames > 0) limit = options.max_frames;
  const DepthStatistics s = depth_statistics(recording, limit);
  const std::optional<GroundTruth> truth = recording.ground_truth();
  const auto& indices = recording.frame_indices();
  const std::optional<double> share = first_frame_workspace_share(recording);
  if (options.json) {
    json j = {{"type", "recording"},
              {"path", path.string()},
              {"frames", recording.frame_count()},
              {"frames_examined", s.frames_examined},
              {"width", c.camera.width},
              {"height", c.camera.height},
              {"has_ir", recording.has_ir()},
              {"has_color", recording.has_color()},
              {"frames_with_ir", s.frames_with_ir},
              {"frames_with_color", s.frames_with_color},
              {"valid_pixel_ratio", {{"mean", s.valid_ratio_mean}, {"min", s.valid_ratio_min}, {"max", s.valid_ratio_max}}},
              {"depth_m", nullptr},
              {"calibration", calibration_to_json(c)},
              {"workspace_share", share ? json(*share) : json()},
              {"ground_truth", nullptr}};
    if (!indices.empty()) j["frame_indices"] = {{"first", indices.front()}, {"last", indices.back()}};
    if (s.valid_pixels > 0) {
      j["depth_m"] = {{"min", s.depth_min_m}, {"max", s.depth_max_m}, {"median", s.depth_median_m}};
    }
    if (truth) {
      j["ground_truth"] = {{"frames", truth->frames.size()}, {"scenario", truth->scenario}};
    }
    print_json(j);
    return kExitSuccess;
  }
  std::vector<std::pair<std::string, std::string>> rows;
  std::string frames = std::to_string(recording.frame_count());
  if (!indices.empty()) frames += " (indices " + std::to_string(indices.front()) + ".." + std::to_string(indices.back()) + ")";
  if (s.frames_examined < recording.frame_count()) frames += ", first " + std::to_string(s.frames_examined) + " examined";
  rows.emplace_back("frames", frames);
  calibration_rows(c, rows, share);
  rows.emplace_back("valid pixels", "mean " + percent(s.valid_ratio_mean) + ", min " + percent(s.valid_ratio_min) +
                                        ", max " + percent(s.valid_ratio_max));
  rows.emplace_back("depth", s.valid_pixels == 0 ? "no valid pixel"
                                                 : fixed(s.depth_min_m, 3) + " .. " + fixed(s.depth_max_m, 3) +
                                                       " m, median " + fixed(s.depth_median_m, 3) + " m");
  rows.emplace_back("IR", recording.has_ir() ? std::to_string(s.frames_with_ir) + " frames" : "no");
  rows.emplace_back("colour", recording.has_color() ? std::to_string(s.frames_with_color) + " frames" : "no");
  std::string gt = "no";
  if (truth) {
    gt = std::to_string(truth->frames.size()) + " frames";
    if (truth->scenario.contains("source")) gt += " (source " + truth->scenario["source"].dump() + ")";
    if (truth->scenario.contains("name")) gt += " (scenario " + truth->scenario["name"].dump() + ")";
  }
  rows.emplace_back("ground truth", gt);
  std::cout << "recording " << path.string() << " (recording v1)\n";
  print_rows(rows);
  return kExitSuccess;
}

int info_cloud(const fs::path& path, const InfoOptions& options) {
  PointCloudFileInfo file;
  const PointCloud cloud = read_point_cloud(path, &file);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    lo = lo.cwiseMin(cloud.points[i].cast<double>());
    hi = hi.cwiseMax(cloud.points[i].cast<double>());
  }
  const std::size_t valid = cloud.count_valid();
  std::vector<std::string> attributes;
  if (cloud.has_normals()) attributes.emplace_back("normals");
  if (cloud.has_colors()) attributes.emplace_back("colours");
  if (cloud.has_intensities()) attributes.emplace_back("intensities");
  if (options.json) {
    json j = {{"type", "point_cloud"},     {"path", path.string()},
              {"format", file.format},     {"encoding", file.encoding},
              {"fields", file.fields},     {"points", cloud.size()},
              {"valid_points", valid},     {"points_in_file", file.points_in_file},
              {"dropped_non_finite", file.dropped_non_finite},
              {"organized", cloud.organized()}, {"width", cloud.width},
              {"height", cloud.height},    {"attributes", attributes},
              {"bounding_box_m", nullptr}};
    if (valid > 0) j["bounding_box_m"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
    print_json(j);
    return kExitSuccess;
  }
  std::vector<std::pair<std::string, std::string>> rows;
  std::string points = std::to_string(cloud.size());
  if (cloud.organized()) {
    points += " (organized " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + ", " +
              std::to_string(valid) + " valid)";
  }
  if (file.dropped_non_finite > 0) points += " (" + std::to_string(file.dropped_non_finite) + " non-finite dropped)";
  rows.emplace_back("points", points);
  std::string fields;
  for (const std::string& f : file.fields) fields += (fields.empty() ? "" : " ") + f;
  rows.emplace_back("fields", fields);
  std::string attribute_text;
  for (const std::string& a : attributes) attribute_text += (attribute_text.empty() ? "" : ", ") + a;
  rows.emplace_back("attributes", attribute_text.empty() ? "positions only" : attribute_text);
  rows.emplace_back("bounding box", valid == 0 ? "empty"
                                               : "min " + vector_text(lo, 4) + " max " + vector_text(hi, 4) +
                                                     " (extent " + vector_text(hi - lo, 4) + ")");
  std::cout << "point cloud " << path.string() << " (" << file.format << ", " << file.encoding << ")\n";
  print_rows(rows);
  return kExitSuccess;
}

int info_json(const fs::path& path, const InfoOptions& options) {
  // The "format" member says which reader applies; a file without one is neither.
  json peek;
  try {
    std::ifstream stream(path);
    peek = json::parse(stream, nullptr, false);
  } catch (...) {
    peek = json();
  }
  const std::string format = peek.is_object() && peek.contains("format") && peek["format"].is_string()
                                 ? peek["format"].get<std::string>()
                                 : "";
  if (format.rfind("recal-ground-truth/", 0) == 0) {
    const GroundTruth truth = read_ground_truth(path);
    if (options.json) {
      print_json({{"type", "ground_truth"}, {"path", path.string()}, {"frames", truth.frames.size()},
                  {"scenario", truth.scenario}});
      return kExitSuccess;
    }
    std::cout << "ground truth " << path.string() << " (recal-ground-truth/1)\n";
    std::vector<std::pair<std::string, std::string>> rows = {{"frames", std::to_string(truth.frames.size())}};
    if (!truth.frames.empty()) rows.emplace_back("first pose", pose_text(truth.frames.front().T_world_camera));
    for (const char* key : {"source", "name", "source_path"}) {
      if (truth.scenario.contains(key)) rows.emplace_back(key, truth.scenario[key].dump());
    }
    if (truth.scenario.contains("notes")) rows.emplace_back("notes", std::to_string(truth.scenario["notes"].size()));
    print_rows(rows);
    return kExitSuccess;
  }
  // Everything else is read as a calibration, so that a damaged one gets the calibration reader's message.
  const Calibration c = read_calibration(path);
  if (options.json) {
    print_json({{"type", "calibration"},
                {"path", path.string()},
                {"calibration", calibration_to_json(c)},
                {"T_world_camera", pose_summary(c.T_world_camera)}});
    return kExitSuccess;
  }
  std::cout << "calibration " << path.string() << " (recal-calibration/1)\n";
  std::vector<std::pair<std::string, std::string>> rows;
  calibration_rows(c, rows);
  print_rows(rows);
  return kExitSuccess;
}

int info_png(const fs::path& path, const InfoOptions& options) {
  const PngHeader header = inspect_png(path);
  json j = {{"type", "image"}, {"path", path.string()}, {"width", header.width}, {"height", header.height},
            {"bit_depth", header.bit_depth}, {"channels", header.channels()}};
  std::string detail;
  if (header.bit_depth == 16 && header.channels() == 1) {
    const Image<std::uint16_t> image = read_png16(path);
    std::size_t nonzero = 0;
    std::uint16_t lo = 65535, hi = 0;
    for (std::uint16_t v : image.pixels) {
      if (v == 0) continue;
      ++nonzero;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const double ratio = static_cast<double>(nonzero) / static_cast<double>(image.size());
    j["nonzero_ratio"] = ratio;
    if (nonzero) j["nonzero_range"] = {lo, hi};
    detail = ", " + percent(ratio) + " non-zero" + (nonzero ? ", values " + std::to_string(lo) + ".." + std::to_string(hi) : "");
  }
  if (options.json) {
    print_json(j);
    return kExitSuccess;
  }
  std::cout << "image " << path.string() << ": " << header.width << "x" << header.height << ", " << header.bit_depth
            << "-bit, " << header.channels() << " channel" << (header.channels() == 1 ? "" : "s") << detail << '\n';
  return kExitSuccess;
}

int info_intrinsics(const fs::path& path, const InfoOptions& options) {
  const Intrinsics k = read_iai_kinect2_intrinsics(path);
  if (options.json) {
    print_json({{"type", "intrinsics"}, {"path", path.string()}, {"camera", intrinsics_to_json(k)}});
    return kExitSuccess;
  }
  std::cout << "intrinsics " << path.string() << " (iai_kinect2 YAML)\n";
  print_rows({{"camera", describe_camera(k)}});
  return kExitSuccess;
}

std::string hex(std::uint64_t value) {
  char text[19];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// A saved reference model (pipeline/reference_model_file.hpp): its size on disk, format and what it was built from.
int info_model(const fs::path& path, const InfoOptions& options) {
  const SavedReferenceModel saved(path);
  const std::uintmax_t bytes = fs::file_size(path);
  const ReferenceModelKey& key = saved.key();
  if (options.json) {
    print_json({{"type", "reference_model"},
                {"path", path.string()},
                {"bytes", bytes},
                {"version", saved.version()},
                {"key", {{"frames", hex(key.frames)}, {"calibration", hex(key.calibration)},
                         {"options", hex(key.options)}, {"first_frame", key.first_frame_checksum}}}});
    return kExitSuccess;
  }
  char size[32];
  std::snprintf(size, sizeof size, "%.1f MB", static_cast<double>(bytes) / 1e6);
  std::cout << "reference model " << path.string() << " (format " << saved.version() << ")\n";
  print_rows({{"size", std::string(size) + " (" + std::to_string(bytes) + " bytes)"},
              {"built from", "frames " + hex(key.frames) + ", calibration " + hex(key.calibration) + ", options " +
                                 hex(key.options)}});
  return kExitSuccess;
}

int run_info(const InfoOptions& options) {
  const fs::path path = options.path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string(), "does not exist");
  if (fs::is_directory(path, ec)) {
    if (!fs::exists(path / "calibration.json", ec)) {
      throw Error(path.string(), "not a recording (no calibration.json); to import a dataset use recal convert");
    }
    return info_recording(path, options);
  }
  const std::string ext = lower_extension(path);
  if (ext == ".pcd" || ext == ".ply") return info_cloud(path, options);
  if (ext == ".json") return info_json(path, options);
  if (ext == ".png") return info_png(path, options);
  if (ext == ".yaml" || ext == ".yml") return info_intrinsics(path, options);
  if (ext == ".refmodel") return info_model(path, options);
  throw Error(path.string(), "recal info reads recordings (directories), .pcd, .ply, .json, .png, .yaml and .refmodel "
                             "files; "
                             "convert other datasets with recal convert");
}

}  // namespace

Command add_info_command(CLI::App& parent) {
  auto options = std::make_shared<InfoOptions>();
  Command command;
  command.app = parent.add_subcommand(
      "info", "Summarise a recording (frames, sizes, valid pixels, depth range, IR/colour, ground truth), a point "
              "cloud (.pcd/.ply: points, fields, bounding box), a calibration or ground truth (.json), a PNG, an "
              "iai_kinect2 YAML or a saved reference model (.refmodel: its size and what it was built from)");
  command.app->add_option("path", options->path, "Recording directory or file")->required();
  command.app->add_flag("--json", options->json, "Machine-readable output");
  command.app->add_option("--max-frames", options->max_frames,
                          "Examine only the first N frames of a recording for pixel statistics")
      ->check(CLI::PositiveNumber);
  command.run = [options] { return run_info(*options); };
  return command;
}

}  // namespace recal::cli
