#include "recal/io/recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "file_bytes.hpp"
#include "json_fields.hpp"
#include "pose_json.hpp"
#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace io_detail;

constexpr const char* kGroundTruthFormat = "recal-ground-truth/1";
constexpr const char* kTimestampsFile = "timestamps.csv";

// A frame file is <digits>.png; anything else in the folder (notes, thumbnails) is not a frame.
std::optional<int> frame_index_of(const fs::path& file) {
  if (file.extension() != ".png") return std::nullopt;
  const std::string stem = file.stem().string();
  if (stem.empty() || stem.size() > 9 || !std::all_of(stem.begin(), stem.end(), [](char c) {
        return c >= '0' && c <= '9';
      })) {
    return std::nullopt;
  }
  return std::stoi(stem);
}

std::vector<int> list_frames(const fs::path& folder) {
  std::vector<int> indices;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return indices;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file()) continue;
    if (const auto index = frame_index_of(entry.path())) indices.push_back(*index);
  }
  if (ec) throw Error(folder.string(), "cannot list the folder: " + ec.message(), ErrorKind::kRuntime);
  std::sort(indices.begin(), indices.end());
  // 12.png and 000012.png name the same frame; which one to read would be a guess.
  const auto duplicate = std::adjacent_find(indices.begin(), indices.end());
  if (duplicate != indices.end()) {
    throw Error(folder.string(), "two files name frame " + std::to_string(*duplicate));
  }
  return indices;
}

std::map<int, double> read_timestamps(const fs::path& file) {
  std::map<int, double> timestamps;
  std::error_code ec;
  if (!fs::exists(file, ec)) return timestamps;
  const std::string text = read_file_bytes(file);
  int line_number = 0;
  for_each_line(text, [&](const std::string& line) {
    ++line_number;
    if (line.empty() || line_number == 1) return;  // the first line is the header "index,timestamp_s"
    int index = 0;
    double t = 0;
    char comma = 0;
    std::istringstream s(line);
    s >> index >> comma >> t;
    if (!s || comma != ',' || index < 0 || !std::isfinite(t)) {
      throw Error(file.string(), "line " + std::to_string(line_number) + " is not \"index,timestamp_s\"");
    }
    timestamps[index] = t;
  });
  return timestamps;
}

std::string format_timestamps(const std::map<int, double>& timestamps) {
  std::string text = "index,timestamp_s\n";
  char buffer[64];
  for (const auto& [index, t] : timestamps) {
    std::snprintf(buffer, sizeof buffer, "%d,%.17g\n", index, t);
    text += buffer;
  }
  return text;
}

template <typename Pixel>
void check_frame_size(const Image<Pixel>& image, int width, int height, const fs::path& file, const char* against) {
  if (!image.same_size(width, height)) {
    throw Error(file.string(), "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                   " but " + against + " is " + std::to_string(width) + "x" + std::to_string(height));
  }
}

}  // namespace

std::string frame_file_name(int index) {
  if (index < 0) throw Error("frame index must not be negative, got " + std::to_string(index), ErrorKind::kUsage);
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%06d.png", index);
  return buffer;
}

const FrameTruth* GroundTruth::find(int index) const {
  for (const FrameTruth& f : frames) {
    if (f.index == index) return &f;
  }
  return nullptr;
}

GroundTruth read_ground_truth(const fs::path& file) {
  const std::string context = file.string();
  const json j = read_json_file(file);
  require_object(j, "the ground truth", context);
  const std::string format = string_value(require_field(j, "format", "format", context), "format", context);
  if (format != kGroundTruthFormat) {
    throw Error(context, "unknown format \"" + format + "\" (this version of recal reads \"" + kGroundTruthFormat +
                             "\")");
  }
  const json& frames = require_field(j, "frames", "frames", context);
  if (!frames.is_array()) throw Error(context, "frames must be an array");
  GroundTruth truth;
  std::set<int> seen;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string field = "frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    require_object(f, field, context);
    FrameTruth t;
    t.index = static_cast<int>(integer(require_field(f, "index", field + ".index", context), field + ".index",
                                       context, 0, 999999999));
    if (!seen.insert(t.index).second) throw Error(context, field + ".index repeats frame " + std::to_string(t.index));
    t.T_world_camera = parse_pose(require_field(f, "T_world_camera", field + ".T_world_camera", context),
                                  field + ".T_world_camera", context);
    if (const auto it = f.find("T_world_bench"); it != f.end()) {
      t.T_world_bench = parse_pose(*it, field + ".T_world_bench", context);
    }
    if (const auto it = f.find("people_mask"); it != f.end()) {
      t.people_mask = string_value(*it, field + ".people_mask", context);
    }
    truth.frames.push_back(std::move(t));
  }
  if (const auto it = j.find("scenario"); it != j.end()) {
    require_object(*it, "scenario", context);
    truth.scenario = *it;
  }
  return truth;
}

void write_ground_truth(const fs::path& file, const GroundTruth& truth) {
  json frames = json::array();
  std::set<int> seen;
  for (const FrameTruth& t : truth.frames) {
    if (t.index < 0 || !seen.insert(t.index).second) {
      throw Error(file.string(), "ground truth frame indices must be unique and not negative (frame " +
                                     std::to_string(t.index) + ")", ErrorKind::kUsage);
    }
    json f = {{"index", t.index}, {"T_world_camera", pose_to_json(t.T_world_camera)}};
    if (t.T_world_bench) f["T_world_bench"] = pose_to_json(*t.T_world_bench);
    if (t.people_mask) f["people_mask"] = *t.people_mask;
    frames.push_back(std::move(f));
  }
  const json scenario = truth.scenario.is_null() ? json::object() : truth.scenario;
  if (!scenario.is_object()) throw Error(file.string(), "scenario must be a JSON object", ErrorKind::kUsage);
  const json j = {{"format", kGroundTruthFormat}, {"frames", frames}, {"scenario", scenario}};
  write_file_atomically(file, pretty_json(j));
}

RecordingReader::RecordingReader(const fs::path& directory) : directory_(directory) { open(nullptr); }

RecordingReader::RecordingReader(const fs::path& directory, const Calibration& fallback) : directory_(directory) {
  open(&fallback);
}

void RecordingReader::open(const Calibration* fallback) {
  std::error_code ec;
  if (!fs::exists(directory_, ec)) throw Error(directory_.string(), "recording does not exist");
  if (!fs::is_directory(directory_, ec)) {
    throw Error(directory_.string(), "a recording is a directory (calibration.json, depth/, ir/, ...)");
  }
  const fs::path calibration_file = directory_ / "calibration.json";
  if (fs::exists(calibration_file, ec)) {
    calibration_ = read_calibration(calibration_file);
  } else if (fallback) {
    calibration_ = *fallback;
    own_calibration_ = false;
  } else {
    throw Error(directory_.string(), "not a recording: calibration.json is missing");
  }
  if (!fs::is_directory(directory_ / "depth", ec)) {
    throw Error(directory_.string(), "not a recording: the depth/ folder is missing");
  }
  refresh();
}

std::size_t RecordingReader::refresh() {
  const std::size_t before = indices_.size();
  indices_ = list_frames(directory_ / "depth");
  has_ir_ = !list_frames(directory_ / "ir").empty();
  has_color_ = !list_frames(directory_ / "color").empty();
  timestamps_ = read_timestamps(directory_ / kTimestampsFile);
  return indices_.size() > before ? indices_.size() - before : 0;
}

Frame RecordingReader::read_frame(int index) const {
  if (!std::binary_search(indices_.begin(), indices_.end(), index)) {
    throw Error(directory_.string(), "the recording has no frame " + std::to_string(index));
  }
  const std::string name = frame_file_name(index);
  Frame frame;
  frame.index = index;
  if (const auto t = timestamps_.find(index); t != timestamps_.end()) frame.timestamp_s = t->second;
  const fs::path depth_file = directory_ / "depth" / name;
  frame.depth = read_png16(depth_file, "depth");
  check_frame_size(frame.depth, calibration_.camera.width, calibration_.camera.height, depth_file,
                   "calibration.json's camera");
  std::error_code ec;
  if (const fs::path ir_file = directory_ / "ir" / name; has_ir_ && fs::exists(ir_file, ec)) {
    frame.ir = read_png16(ir_file, "IR");
    check_frame_size(*frame.ir, frame.depth.width, frame.depth.height, ir_file, "its depth image");
  }
  if (const fs::path color_file = directory_ / "color" / name; has_color_ && fs::exists(color_file, ec)) {
    frame.color = read_color_image(color_file);
    check_frame_size(*frame.color, frame.depth.width, frame.depth.height, color_file, "its depth image");
  }
  return frame;
}

FrameStatus RecordingReader::frame_status(int index, bool expect_ir) const {
  const std::string name = frame_file_name(index);
  FrameStatus status;
  for (const std::string folder : {"depth", "ir", "color"}) {
    const fs::path file = directory_ / folder / name;
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      if (folder == "ir" && expect_ir) {
        status.complete = false;
        status.missing_ir = true;
        status.reason = file.string() + ": the frame's depth image is there, its IR image is not";
        return status;
      }
      continue;
    }
    if (const std::optional<std::string> why = unfinished_image(file)) {
      status.complete = false;
      status.reason = file.string() + ": " + *why;
      return status;
    }
  }
  return status;
}

std::optional<GroundTruth> RecordingReader::ground_truth() const {
  const fs::path file = directory_ / "ground_truth.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  return read_ground_truth(file);
}

RecordingWriter::RecordingWriter(const fs::path& directory, const Calibration& calibration)
    : directory_(directory), calibration_(calibration) {
  calibration_.validate((directory_ / "calibration.json").string());
  std::error_code ec;
  fs::create_directories(directory_ / "depth", ec);
  if (ec) throw Error(directory_.string(), "cannot create the recording: " + ec.message(), ErrorKind::kRuntime);
  write_calibration(directory_ / "calibration.json", calibration_);
  timestamps_ = read_timestamps(directory_ / kTimestampsFile);
}

void RecordingWriter::write_frame(const Frame& frame) {
  const std::string name = frame_file_name(frame.index);
  const fs::path depth_file = directory_ / "depth" / name;
  auto check = [&](auto& image, const fs::path& file) {
    if (!image.same_size(calibration_.camera.width, calibration_.camera.height) ||
        image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
      throw Error(file.string(), "cannot write a " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                     " image into a recording whose camera is " +
                                     std::to_string(calibration_.camera.width) + "x" +
                                     std::to_string(calibration_.camera.height),
                  ErrorKind::kUsage);
    }
  };
  check(frame.depth, depth_file);
  auto folder = [&](const char* sub) {
    std::error_code ec;
    fs::create_directories(directory_ / sub, ec);
    if (ec) throw Error((directory_ / sub).string(), "cannot create: " + ec.message(), ErrorKind::kRuntime);
    return directory_ / sub / name;
  };
  // IR and colour first: a reader that lists depth/ while the recording grows finds a frame complete.
  if (frame.ir) {
    const fs::path file = folder("ir");
    check(*frame.ir, file);
    write_png16(file, *frame.ir);
  }
  if (frame.color) {
    const fs::path file = folder("color");
    check(*frame.color, file);
    write_color_png(file, *frame.color);
  }
  write_png16(depth_file, frame.depth);
  if (frame.timestamp_s != 0.0) {
    timestamps_[frame.index] = frame.timestamp_s;
    write_file_atomically(directory_ / kTimestampsFile, format_timestamps(timestamps_), false);
  }
}

std::string RecordingWriter::write_mask(int index, const GrayImage& mask) {
  if (!mask.same_size(calibration_.camera.width, calibration_.camera.height)) {
    throw Error((directory_ / "masks").string(), "a mask must have the camera's size", ErrorKind::kUsage);
  }
  std::error_code ec;
  fs::create_directories(directory_ / "masks", ec);
  if (ec) throw Error((directory_ / "masks").string(), "cannot create: " + ec.message(), ErrorKind::kRuntime);
  const std::string relative = "masks/" + frame_file_name(index);
  write_gray_png(directory_ / relative, mask);
  return relative;
}

void RecordingWriter::write_ground_truth(const GroundTruth& truth) {
  recal::write_ground_truth(directory_ / "ground_truth.json", truth);
}

}  // namespace recal
