// TUM RGB-D benchmark layouts (Sturm et al., IROS 2012, "File Formats" of the dataset page): a sequence with
// rgb.txt / depth.txt ("timestamp filename") and groundtruth.txt ("timestamp tx ty tz qx qy qz qw", the colour
// camera's optical centre in the motion-capture world, i.e. T_world_camera), and the two-frame pairs of
// tum_fr1_xyz_dvo_pairs. Depth is 16-bit PNG at 5000 units per metre, registered to the colour image, 0 = no data.
#include <algorithm>
#include <cmath>
#include <map>

#include "import_common.hpp"
#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"

namespace recal::io_detail {
namespace {

namespace fs = std::filesystem;

constexpr double kTumDepthScale = 1.0 / 5000.0;  // [m per unit]
// TUM's associate.py default: colour and depth taken within 20 ms are one capture.
constexpr double kMaxAssociationGap_s = 0.02;
// Ground truth is motion capture at 100 Hz; interpolating across a longer dropout would invent motion.
constexpr double kMaxGroundTruthGap_s = 0.1;

// The ROS default intrinsics for the Kinect v1; TUM's pre-registered depth uses them, and the pairs'
// kinect_params.txt says the same.
Calibration tum_default_calibration(int width, int height, ImportResult& result) {
  Calibration c;
  c.depth_noise = DepthNoiseModel::structured_light();  // a Kinect v1 / PrimeSense class sensor
  c.camera = pinhole(width, height, 525.0, 319.5, 239.5);
  c.depth_scale_m = kTumDepthScale;
  c.invalid_depth_values = {0};
  result.notes.push_back("TUM files carry no intrinsics: used the Kinect v1 ROS default fx = fy = 525, cx = 319.5, "
                         "cy = 239.5 (pre-registered depth); give --intrinsics to override");
  return c;
}

struct Stamped {
  double t = 0;
  std::string file;
};

std::vector<Stamped> read_file_list(const fs::path& list) {
  std::vector<Stamped> entries;
  for (const NumberLine& line : read_table(list)) {
    if (line.tokens.size() != 2) {
      throw Error(list.string(), "line " + std::to_string(line.line) + ": expected \"timestamp filename\"");
    }
    entries.push_back({to_number(line.tokens[0], list, line.line), line.tokens[1]});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });
  return entries;
}

struct StampedPose {
  double t = 0;
  Eigen::Isometry3d T;
};

std::vector<StampedPose> read_trajectory(const fs::path& file) {
  std::vector<StampedPose> poses;
  for (const NumberLine& line : read_table(file)) {
    if (line.tokens.size() != 8) {
      throw Error(file.string(), "line " + std::to_string(line.line) + ": expected \"timestamp tx ty tz qx qy qz qw\"");
    }
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = to_number(line.tokens[static_cast<std::size_t>(i)], file, line.line);
    poses.push_back({v[0], pose_from_tum(v + 1, file.string() + ": line " + std::to_string(line.line))});
  }
  std::stable_sort(poses.begin(), poses.end(), [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  return poses;
}

// Pose at time t: translation linear, rotation slerp between the bracketing samples.
std::optional<Eigen::Isometry3d> interpolate(const std::vector<StampedPose>& poses, double t) {
  const auto after = std::lower_bound(poses.begin(), poses.end(), t,
                                      [](const StampedPose& p, double time) { return p.t < time; });
  if (after == poses.end()) return std::nullopt;
  if (after->t == t) return after->T;
  if (after == poses.begin()) return std::nullopt;
  const auto before = after - 1;
  const double gap = after->t - before->t;
  if (gap > kMaxGroundTruthGap_s) return std::nullopt;
  const double a = (t - before->t) / gap;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = (1 - a) * before->T.translation() + a * after->T.translation();
  const Eigen::Quaterniond q0(before->T.linear()), q1(after->T.linear());
  T.linear() = q0.slerp(a, q1).normalized().toRotationMatrix();
  return T;
}

// Greedy one-to-one association by smallest time difference, as TUM's associate.py does.
std::map<std::size_t, std::size_t> associate(const std::vector<Stamped>& depth, const std::vector<Stamped>& rgb) {
  struct Candidate {
    double dt;
    std::size_t d, c;
  };
  std::vector<Candidate> candidates;
  for (std::size_t d = 0; d < depth.size(); ++d) {
    auto it = std::lower_bound(rgb.begin(), rgb.end(), depth[d].t - kMaxAssociationGap_s,
                               [](const Stamped& s, double time) { return s.t < time; });
    for (; it != rgb.end() && it->t <= depth[d].t + kMaxAssociationGap_s; ++it) {
      candidates.push_back({std::abs(it->t - depth[d].t), d, static_cast<std::size_t>(it - rgb.begin())});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });
  std::map<std::size_t, std::size_t> pairs;
  std::vector<bool> used(rgb.size(), false);
  for (const Candidate& c : candidates) {
    if (pairs.count(c.d) || used[c.c]) continue;
    pairs[c.d] = c.c;
    used[c.c] = true;
  }
  return pairs;
}

// TUM stores colour as 8-bit RGB PNG; recordings keep colour only when it matches the depth grid.
std::optional<ColorImage> colour_for(const fs::path& file, const DepthImage& depth) {
  ColorImage c = read_color_image(file);
  if (!c.same_size(depth)) {
    throw Error(file.string(), "colour image is " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                                   " but the depth image is " + std::to_string(depth.width) + "x" +
                                   std::to_string(depth.height) + " (TUM pre-registers them 1:1)");
  }
  return c;
}

}  // namespace

ImportResult import_tum(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  ImportResult result;
  const std::vector<Stamped> depth = read_file_list(input / "depth.txt");
  if (depth.empty()) throw Error((input / "depth.txt").string(), "lists no depth images");
  std::vector<Stamped> rgb;
  std::error_code ec;
  if (fs::exists(input / "rgb.txt", ec)) rgb = read_file_list(input / "rgb.txt");
  std::vector<StampedPose> truth_samples;
  const bool has_truth_file = fs::exists(input / "groundtruth.txt", ec);
  if (has_truth_file) truth_samples = read_trajectory(input / "groundtruth.txt");
  const auto pairs = associate(depth, rgb);

  const std::size_t n = frame_limit(depth.size(), options);
  const DepthImage first = read_png16(input / depth[0].file, "depth");
  Calibration calibration = tum_default_calibration(first.width, first.height, result);
  GroundTruth truth;
  std::vector<std::size_t> without_truth;
  for (std::size_t i = 0; i < n; ++i) {
    if (const auto T = interpolate(truth_samples, depth[i].t)) {
      truth.frames.push_back({static_cast<int>(i), *T, std::nullopt, std::nullopt});
    } else if (has_truth_file) {
      without_truth.push_back(i);
    }
  }
  anchor_to_first_truth(calibration, truth, result);
  if (!without_truth.empty()) {
    result.notes.push_back(std::to_string(without_truth.size()) +
                           " frames lie outside the ground truth (or in a gap over 0.1 s) and have none");
  }
  apply_intrinsics_override(calibration, options, result);

  RecordingWriter writer(output, calibration);
  nlohmann::json sources = nlohmann::json::array();
  std::size_t with_colour = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Frame frame;
    frame.index = static_cast<int>(i);
    frame.timestamp_s = depth[i].t;
    frame.depth = i == 0 ? first : read_next_depth(input / depth[i].file, first);
    if (const auto match = pairs.find(i); match != pairs.end()) {
      frame.color = colour_for(input / rgb[match->second].file, frame.depth);
      ++with_colour;
    }
    writer.write_frame(frame);
    sources.push_back(depth[i].file);
  }
  if (!rgb.empty() && with_colour < n) {
    result.notes.push_back(std::to_string(n - with_colour) + " frames have no colour image within 20 ms");
  }
  result.has_color = with_colour > 0;
  finish_import(writer, truth, result, "tum", input, sources, n);
  return result;
}

ImportResult import_tum_pair(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  ImportResult result;
  const char* const names[] = {"prev", "curr"};
  const std::size_t n = frame_limit(2, options);
  std::vector<Frame> frames;
  GroundTruth truth;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name = names[i];
    Frame frame;
    frame.index = static_cast<int>(i);
    frame.depth = read_png16(input / ("dep_" + name + ".png"), "depth");
    std::error_code ec;
    if (const fs::path img = input / ("img_" + name + ".png"); fs::exists(img, ec)) {
      frame.color = colour_for(img, frame.depth);
    }
    const fs::path pose_file = input / ("pose_" + name + ".txt");
    if (fs::exists(pose_file, ec)) {
      const auto lines = read_table(pose_file);
      if (lines.size() != 1 || lines[0].tokens.size() != 7) {
        throw Error(pose_file.string(), "expected one line \"tx ty tz qx qy qz qw\"");
      }
      double v[7];
      for (int k = 0; k < 7; ++k) v[k] = to_number(lines[0].tokens[static_cast<std::size_t>(k)], pose_file, lines[0].line);
      truth.frames.push_back({frame.index, pose_from_tum(v, pose_file.string()), std::nullopt, std::nullopt});
    }
    if (!frames.empty() && !frame.depth.same_size(frames.front().depth)) {
      throw Error((input / ("dep_" + name + ".png")).string(), "depth images of the pair differ in size");
    }
    frames.push_back(std::move(frame));
  }
  Calibration calibration;
  calibration.depth_noise = DepthNoiseModel::structured_light();  // a Kinect v1 / PrimeSense class sensor
  std::error_code ec;
  fs::path params = input / "kinect_params.txt";
  if (!fs::exists(params, ec)) params = input.parent_path() / "kinect_params.txt";
  if (fs::exists(params, ec)) {
    calibration.camera = read_camera_matrix_text(params, frames[0].depth.width, frames[0].depth.height);
    calibration.depth_scale_m = kTumDepthScale;
    calibration.invalid_depth_values = {0};
    result.notes.push_back("intrinsics from " + params.string());
  } else {
    calibration = tum_default_calibration(frames[0].depth.width, frames[0].depth.height, result);
  }
  result.notes.push_back("poses are rounded to 4 decimals in the source (about 0.1 mm and 0.01 degree)");
  anchor_to_first_truth(calibration, truth, result);
  apply_intrinsics_override(calibration, options, result);
  RecordingWriter writer(output, calibration);
  for (const Frame& f : frames) writer.write_frame(f);
  result.has_color = frames[0].color.has_value();
  finish_import(writer, truth, result, "tum-pair", input, std::vector<std::string>(names, names + n), n);
  return result;
}

}  // namespace recal::io_detail
