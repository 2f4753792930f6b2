#include "recal/io/importers.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <stdexcept>

#include "file_bytes.hpp"
#include "import_common.hpp"
#include "recal/core/error.hpp"
#include "recal/io/calibration_io.hpp"

namespace recal {

namespace fs = std::filesystem;
using namespace io_detail;

namespace {

struct FormatName {
  DatasetFormat format;
  const char* name;
};
constexpr FormatName kFormatNames[] = {
    {DatasetFormat::kAuto, "auto"},          {DatasetFormat::kTum, "tum"},
    {DatasetFormat::kTumPair, "tum-pair"},   {DatasetFormat::kSevenScenes, "7scenes"},
    {DatasetFormat::kRedwood, "redwood"},    {DatasetFormat::kAzureMkv, "azure-mkv"},
};

bool has_redwood_camera_json(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("camera", 0) == 0 && entry.path().extension() == ".json") return true;
  }
  return false;
}

// The size an !!opencv-matrix declares, checked before OpenCV allocates rows x cols elements for it.
void check_matrix_size(const cv::FileNode& node, const char* name, int max_elements, const std::string& context) {
  if (!node.isMap() || !node["rows"].isInt() || !node["cols"].isInt()) {
    throw Error(context, std::string(name) + " must be an !!opencv-matrix with integer rows and cols");
  }
  const int rows = static_cast<int>(node["rows"]), cols = static_cast<int>(node["cols"]);
  if (rows < 1 || cols < 1 || rows > max_elements || cols > max_elements || rows * cols > max_elements) {
    throw Error(context, std::string(name) + " declares a " + std::to_string(rows) + "x" + std::to_string(cols) +
                             " matrix (at most " + std::to_string(max_elements) + " values expected)");
  }
}

// OpenCV 4.6's YAML parser hangs on some malformed files (after a top-level collection that ends early it skips
// three bytes, taking them for "---", and loops forever on a '-' it then finds) and misreads others, so the text is
// first held to the shape FileStorage writes, which every iai_kinect2 file has: printable ASCII; directives and
// comments; at most one "---" before the content and "..." only at its end; every unindented content line a key.
void check_yaml_text(const std::string& text, const std::string& context) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 || c > 0x7e) && c != '\n' && c != '\r' && c != '\t') {
      throw Error(context, "not an OpenCV FileStorage YAML file (byte " + std::to_string(i) +
                               " is not printable ASCII)");
    }
  }
  bool content = false, ended = false;
  std::size_t line_start = 0, line_number = 0;
  while (line_start < text.size()) {
    std::size_t end = text.find('\n', line_start);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + line_start, end - line_start);
    line_start = end + 1;
    ++line_number;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    const auto fail = [&](const std::string& what) {
      throw Error(context, "not an OpenCV FileStorage YAML file (line " + std::to_string(line_number) + ": " + what +
                               ")");
    };
    if (ended) fail("text after the end of the document");
    if (line.rfind("---", 0) == 0) {
      if (content) fail("holds more than one YAML document");
      if (line != "---") fail("text after ---");
      content = true;
    } else if (line == "...") {
      ended = true;
    } else if (line[0] == '%') {
      if (content) fail("a directive inside the document");
    } else if (line[0] == ' ' || line[0] == '\t') {
      if (!content) fail("indented text before the first key");
    } else if (std::isalpha(static_cast<unsigned char>(line[0])) || line[0] == '_') {
      content = true;
    } else {
      fail("expected a key at the start of the line");
    }
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::string to_string(DatasetFormat format) {
  for (const FormatName& f : kFormatNames) {
    if (f.format == format) return f.name;
  }
  return "?";
}

DatasetFormat dataset_format_from_string(std::string_view name) {
  std::string known;
  for (const FormatName& f : kFormatNames) {
    if (name == f.name) return f.format;
    known += known.empty() ? f.name : std::string(", ") + f.name;
  }
  throw Error("unknown dataset format \"" + std::string(name) + "\" (known: " + known + ")", ErrorKind::kUsage);
}

DatasetFormat detect_dataset_format(const fs::path& input) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw Error(input.string(), "does not exist");
  if (fs::is_regular_file(input, ec)) {
    if (lower(input.extension().string()) == ".mkv") return DatasetFormat::kAzureMkv;
    throw Error(input.string(), "cannot tell the dataset format of this file (recal converts Azure Kinect .mkv files "
                                "and dataset directories; see --format)");
  }
  auto has = [&](const char* name) { return fs::exists(input / name, ec); };
  if (has("calibration.json") && fs::is_directory(input / "depth", ec)) {
    throw Error(input.string(), "is already a recal recording");
  }
  if (has("rgb.txt") && has("depth.txt")) return DatasetFormat::kTum;
  if (has("dep_prev.png") && has("dep_curr.png")) return DatasetFormat::kTumPair;
  if (!seven_scenes_frame_folder(input).empty()) return DatasetFormat::kSevenScenes;
  if (fs::is_directory(input / "depth", ec) &&
      (has("trajectory.log") || has("rgbd.match") || has_redwood_camera_json(input))) {
    return DatasetFormat::kRedwood;
  }
  throw Error(input.string(), "cannot tell the dataset layout (expected TUM rgb.txt + depth.txt, a TUM pair "
                              "dep_prev.png + dep_curr.png, 7-Scenes frame-*.depth.png, or Redwood depth/ + "
                              "trajectory.log); see --format");
}

ImportResult import_dataset(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  const DatasetFormat format =
      options.format == DatasetFormat::kAuto ? detect_dataset_format(input) : options.format;
  std::error_code ec;
  if (!fs::exists(input, ec)) throw Error(input.string(), "does not exist");
  if (options.max_frames && *options.max_frames == 0) {
    throw Error("--max-frames must be at least 1", ErrorKind::kUsage);
  }
  StagedOutput staged(output);
  ImportResult result;
  switch (format) {
    case DatasetFormat::kTum: result = import_tum(input, staged.path(), options); break;
    case DatasetFormat::kTumPair: result = import_tum_pair(input, staged.path(), options); break;
    case DatasetFormat::kSevenScenes: result = import_seven_scenes(input, staged.path(), options); break;
    case DatasetFormat::kRedwood: result = import_redwood(input, staged.path(), options); break;
    case DatasetFormat::kAzureMkv: result = import_azure_mkv(input, staged.path(), options); break;
    case DatasetFormat::kAuto: break;
  }
  result.format = format;
  // The result must be what RecordingReader accepts; a failure here is a bug in an importer, caught before the
  // recording is put in place.
  const RecordingReader check(staged.path());
  if (check.frame_count() != result.frames) {
    throw Error(output.string(), "import wrote " + std::to_string(check.frame_count()) + " frames, expected " +
                                     std::to_string(result.frames), ErrorKind::kRuntime);
  }
  staged.commit();
  for (const fs::path& stale : staged.stale_removed()) {
    result.notes.push_back("removed " + stale.string() + ", left behind by an import that was interrupted");
  }
  return result;
}

Intrinsics read_iai_kinect2_intrinsics(const fs::path& file, std::optional<int> width, std::optional<int> height) {
  const std::string context = file.string();
  const std::string text = read_file_bytes(file);  // names a missing file in recal's words
  check_yaml_text(text, context);
  cv::Mat K, D;
  try {
    cv::FileStorage storage(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!storage.isOpened()) throw Error(context, "not an OpenCV FileStorage YAML file");
    const cv::FileNode k = storage["cameraMatrix"];
    const cv::FileNode d = storage["distortionCoefficients"];
    if (k.empty()) throw Error(context, "missing field cameraMatrix");
    if (d.empty()) throw Error(context, "missing field distortionCoefficients");
    check_matrix_size(k, "cameraMatrix", 9, context);
    check_matrix_size(d, "distortionCoefficients", 8, context);
    k >> K;
    d >> D;
  } catch (const cv::Exception& e) {
    throw Error(context, "not a valid OpenCV FileStorage YAML file (" + std::string(e.err) + ")");
  } catch (const std::length_error& e) {
    // OpenCV's YAML parser computes a negative string length on some malformed keys and std::string refuses it.
    throw Error(context, "not a valid OpenCV FileStorage YAML file (the parser failed: " + std::string(e.what()) + ")");
  }
  if (K.rows != 3 || K.cols != 3 || K.channels() != 1) throw Error(context, "cameraMatrix must be a 3x3 matrix");
  const std::size_t nd = D.total();
  if (D.channels() != 1 || (nd != 4 && nd != 5 && nd != 8)) {
    throw Error(context, "distortionCoefficients must hold 4, 5 or 8 values (k1 k2 p1 p2 [k3 [k4 k5 k6]])");
  }
  K.convertTo(K, CV_64F);
  D.convertTo(D, CV_64F);
  const std::string name = file.filename().string();
  int w = 0, h = 0;
  if (name.find("color") != std::string::npos) {
    w = 1920, h = 1080;
  } else if (name.find("ir") != std::string::npos || name.find("depth") != std::string::npos) {
    w = 512, h = 424;
  }
  w = width.value_or(w);
  h = height.value_or(h);
  if (w <= 0 || h <= 0) {
    throw Error(context, "the image size is not in the file and cannot be told from its name (calib_ir.yaml, "
                         "calib_color.yaml); give it explicitly");
  }
  Eigen::Matrix3d Ke;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Ke(r, c) = K.at<double>(r, c);
  }
  Intrinsics intrinsics = intrinsics_from_matrix(Ke, w, h, context + ": cameraMatrix");
  const auto* dv = D.ptr<double>();
  Distortion& dist = intrinsics.distortion;
  dist.k1 = dv[0];
  dist.k2 = dv[1];
  dist.p1 = dv[2];
  dist.p2 = dv[3];
  if (nd >= 5) dist.k3 = dv[4];
  if (nd == 8) {
    dist.k4 = dv[5];
    dist.k5 = dv[6];
    dist.k6 = dv[7];
  }
  intrinsics.validate(context);
  if (intrinsics.cx < 0 || intrinsics.cx >= w || intrinsics.cy < 0 || intrinsics.cy >= h) {
    throw Error(context, "principal point lies outside the " + std::to_string(w) + "x" + std::to_string(h) +
                             " image: wrong image size for this file?");
  }
  return intrinsics;
}

Intrinsics read_intrinsics_file(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".yaml" || ext == ".yml") return read_iai_kinect2_intrinsics(file);
  if (ext == ".json") return read_calibration(file).camera;
  throw Error(file.string(), "unknown intrinsics file type (an iai_kinect2 .yaml or a recal calibration.json)",
              ErrorKind::kUsage);
}

}  // namespace recal
