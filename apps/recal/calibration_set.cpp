// recal calibration set TARGET: sets up a cell - the camera's pose in the cell (T_world_camera) and the bench's
// workspace box in a calibration.json - through the calibration store (atomic, the previous file kept in its
// history), after checking that both are plausible for what the reference recording sees.
#include <algorithm>
#include <iostream>
#include <memory>

#include "cell_checks.hpp"
#include "commands.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "text_format.hpp"
#include "verdict_output.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SetOptions {
  std::string target;
  std::string reference;  ///< for a file outside a recording: the recording whose frames its pose was taken at
  std::string matrix;
  std::string translation;
  std::string quaternion;
  std::optional<double> roll_deg, pitch_deg, yaw_deg;
  bool orthonormalise = false;
  std::string workspace_min, workspace_max;
  std::vector<std::string> around, around_pixels;
  double margin_m = 0.05;
  std::string parent_frame, child_frame;  ///< empty: as they are
  bool force = false;
  bool json = false;
};

// A rotation typed with four decimals is off by ~1e-4; one further than this from any rotation is a wrong number,
// which --orthonormalise must not quietly turn into some rotation.
constexpr double kMaxOrthonormalisation = 1e-2;

// The calibration file to set and the recording whose first frame it describes (none for a file on its own).
struct Target {
  fs::path file;
  std::unique_ptr<RecordingReader> recording;
  bool own_recording = false;  ///< the file is the recording's calibration.json
};

Target resolve_target(const SetOptions& o) {
  Target t;
  std::error_code ec;
  const fs::path target = o.target;
  if (fs::is_directory(target, ec)) {
    t.recording = std::make_unique<RecordingReader>(target);
    t.file = target / "calibration.json";
    t.own_recording = true;
  } else if (!fs::exists(target, ec)) {
    throw Error(o.target, "does not exist (give a recording or a calibration.json)");
  } else if (const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
             target.filename() == "calibration.json" && fs::is_directory(folder / "depth", ec)) {
    t.recording = std::make_unique<RecordingReader>(folder);
    t.file = target;
    t.own_recording = true;
  } else {
    t.file = target;
  }
  if (!o.reference.empty()) {
    if (t.own_recording) {
      throw Error("--reference is for a calibration file outside a recording; " + t.file.string() +
                      " is the calibration of " + t.recording->directory().string(),
                  ErrorKind::kUsage);
    }
    t.recording = std::make_unique<RecordingReader>(o.reference);
  }
  if (t.recording && t.recording->frame_count() == 0) {
    throw Error(t.recording->directory().string(), "the recording has no frames: the pose and the workspace are "
                                                   "set for what its first frame sees");
  }
  return t;
}

Eigen::Matrix3d checked_rotation(const Eigen::Matrix3d& R, bool orthonormalise, const std::string& flag,
                                 std::string& note) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const std::string measured = "|R^T R - I| = " + scientific(error, 1) + ", det R = " + fixed(R.determinant(), 6);
  if (R.determinant() <= 0) {
    throw Error(flag + ": the rotation is a reflection or singular (" + measured + "): check the numbers",
                ErrorKind::kUsage);
  }
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = R;
  if (is_rigid(M)) return R;
  if (!orthonormalise) {
    throw Error(flag + ": the rotation is not orthonormal within 1e-6 (" + measured + "), as happens when it is "
                       "typed with few decimals; add --orthonormalise to use the nearest rotation",
                ErrorKind::kUsage);
  }
  if (error > kMaxOrthonormalisation) {
    throw Error(flag + ": the rotation is too far from any rotation to be one typed with few decimals (" + measured +
                    "); check the numbers",
                ErrorKind::kUsage);
  }
  note = "rotation orthonormalised (" + measured + " before)";
  return nearest_rotation(R);
}

// The pose the flags describe, from `current` for the parts they leave out; none when no pose flag is given.
std::optional<Eigen::Isometry3d> pose_from_flags(const SetOptions& o, const Eigen::Isometry3d& current,
                                                 std::string& note) {
  const bool rpy = o.roll_deg || o.pitch_deg || o.yaw_deg;
  if (!o.matrix.empty() && (!o.translation.empty() || !o.quaternion.empty() || rpy)) {
    throw Error("--matrix gives the whole pose; it does not go with --translation, --quaternion or the angles",
                ErrorKind::kUsage);
  }
  if (!o.quaternion.empty() && rpy) {
    throw Error("give the rotation once: --quaternion or --roll-deg/--pitch-deg/--yaw-deg", ErrorKind::kUsage);
  }
  if (o.orthonormalise && o.matrix.empty() && o.quaternion.empty()) {
    throw Error("--orthonormalise applies to a rotation given by --matrix or --quaternion", ErrorKind::kUsage);
  }
  if (!o.matrix.empty()) {
    const std::vector<double> v = numbers_from_text(o.matrix, 16, "--matrix", "(the 4x4 row by row)");
    const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      throw Error("--matrix: the last row must be 0 0 0 1", ErrorKind::kUsage);
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = checked_rotation(M.topLeftCorner<3, 3>(), o.orthonormalise, "--matrix", note);
    T.translation() = M.topRightCorner<3, 1>();
    return T;
  }
  if (o.translation.empty() && o.quaternion.empty() && !rpy) return std::nullopt;
  Eigen::Isometry3d T = current;
  if (!o.translation.empty()) T.translation() = vector_from_text(o.translation, "--translation", "x,y,z [m]");
  if (!o.quaternion.empty()) {
    const std::vector<double> q = numbers_from_text(o.quaternion, 4, "--quaternion", "qx,qy,qz,qw");
    const Eigen::Quaterniond quaternion(q[3], q[0], q[1], q[2]);  // Eigen takes w first
    const double norm = quaternion.norm();
    if (std::abs(norm - 1) > 1e-6 && !o.orthonormalise) {
      throw Error("--quaternion has norm " + fixed(norm, 7) + ", not 1, as happens when it is typed with few "
                  "decimals; add --orthonormalise to normalise it",
                  ErrorKind::kUsage);
    }
    if (std::abs(norm - 1) > kMaxOrthonormalisation) {
      throw Error("--quaternion has norm " + fixed(norm, 7) + ": too far from 1 to be a rotation typed with few "
                  "decimals; check the numbers and their order (qx,qy,qz,qw)",
                  ErrorKind::kUsage);
    }
    if (std::abs(norm - 1) > 1e-6) note = "quaternion normalised (its norm was " + fixed(norm, 7) + ")";
    T.linear() = quaternion.normalized().toRotationMatrix();
  }
  if (rpy) {
    T.linear() = make_pose_rpy(deg_to_rad(o.roll_deg.value_or(0)), deg_to_rad(o.pitch_deg.value_or(0)),
                               deg_to_rad(o.yaw_deg.value_or(0)), Eigen::Vector3d::Zero())
                     .linear();
  }
  return T;
}

// A point of the reference's first frame picked by its pixel, in the world: the depth at the pixel, or the median
// of the valid depths around it when the pixel itself has none (edges, dark spots).
Eigen::Vector3d world_point_of_pixel(const std::string& text, const Frame& frame, const Calibration& c,
                                     const Eigen::Isometry3d& T_world_camera, const std::string& recording) {
  const std::vector<double> uv = numbers_from_text(text, 2, "--workspace-around-pixel", "u,v [px]");
  const int u = static_cast<int>(std::lround(uv[0])), v = static_cast<int>(std::lround(uv[1]));
  if (u < 0 || v < 0 || u >= frame.depth.width || v >= frame.depth.height) {
    throw Error("--workspace-around-pixel " + text + " lies outside the " + std::to_string(frame.depth.width) + "x" +
                    std::to_string(frame.depth.height) + " image",
                ErrorKind::kUsage);
  }
  std::vector<std::uint16_t> depths;
  for (int radius = 0; radius <= 2 && depths.empty(); radius += 2) {
    for (int y = std::max(0, v - radius); y <= std::min(frame.depth.height - 1, v + radius); ++y) {
      for (int x = std::max(0, u - radius); x <= std::min(frame.depth.width - 1, u + radius); ++x) {
        if (c.is_valid_depth(frame.depth.at(x, y))) depths.push_back(frame.depth.at(x, y));
      }
    }
  }
  if (depths.empty()) {
    throw Error(recording, "pixel " + std::to_string(u) + "," + std::to_string(v) + " of the first frame has no " +
                               "valid depth near it (--workspace-around-pixel): pick a point on the bench");
  }
  std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2), depths.end());
  const double depth_m = c.depth_scale_m * depths[depths.size() / 2];
  return T_world_camera * (depth_m * c.camera.unproject(Eigen::Vector2d(u, v)));
}

// The workspace the flags describe; none when no workspace flag is given.
std::optional<AlignedBox> workspace_from_flags(const SetOptions& o, const Target& target, const Calibration& c,
                                               const Eigen::Isometry3d& T_capture) {
  const bool corners = !o.workspace_min.empty() || !o.workspace_max.empty();
  const bool points = !o.around.empty() || !o.around_pixels.empty();
  if (corners && points) {
    throw Error("give the workspace once: --workspace-min/--workspace-max or --workspace-around(-pixel)",
                ErrorKind::kUsage);
  }
  if (corners) {
    if (o.workspace_min.empty() || o.workspace_max.empty()) {
      throw Error("--workspace-min and --workspace-max go together", ErrorKind::kUsage);
    }
    AlignedBox box;
    box.min = vector_from_text(o.workspace_min, "--workspace-min", "x,y,z [m]");
    box.max = vector_from_text(o.workspace_max, "--workspace-max", "x,y,z [m]");
    if (!box.valid()) {
      throw Error("--workspace-min must not exceed --workspace-max on any axis (got " + vector_text(box.min) +
                      " and " + vector_text(box.max) + ")",
                  ErrorKind::kUsage);
    }
    return box;
  }
  if (!points) return std::nullopt;
  std::vector<Eigen::Vector3d> world;
  for (const std::string& p : o.around) world.push_back(vector_from_text(p, "--workspace-around", "x,y,z [m]"));
  if (!o.around_pixels.empty()) {
    if (!target.recording) {
      throw Error("--workspace-around-pixel picks points of a recording's first frame: give a recording, or "
                  "--reference for a calibration file outside one",
                  ErrorKind::kUsage);
    }
    const RecordingReader& r = *target.recording;
    const Frame first = r.read_frame(r.frame_indices().front());
    for (const std::string& p : o.around_pixels) {
      world.push_back(world_point_of_pixel(p, first, c, T_capture, r.directory().string()));
    }
  }
  if (!(o.margin_m >= 0)) throw Error("--workspace-margin-m must not be negative", ErrorKind::kUsage);
  AlignedBox box{world.front(), world.front()};
  for (const Eigen::Vector3d& p : world) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  box.min.array() -= o.margin_m;
  box.max.array() += o.margin_m;
  return box;
}

// The capture pose of the file's frames, for a change that leaves the pose as it is: it must be known, or the
// anchor written now would name the wrong pose.
Eigen::Isometry3d known_capture_pose(const Calibration& c, const fs::path& file, const std::string& checksum) {
  const CalibrationSource source{&c, file.string(), !CalibrationStore(file).history().empty()};
  try {
    return anchored_calibration(source, std::nullopt, checksum).T_world_camera;
  } catch (const Error& e) {
    const std::string prefix = "[recal] " + e.file() + ": ";
    const std::string what = e.what();
    throw Error(e.file(), (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what) +
                              "; or set the pose again (--matrix, --translation, ...): the pose set is the one the "
                              "reference frames were captured at");
  }
}

bool has_pose_flags(const SetOptions& o) {
  return !o.matrix.empty() || !o.translation.empty() || !o.quaternion.empty() || o.roll_deg || o.pitch_deg ||
         o.yaw_deg;
}

bool has_frame_flags(const SetOptions& o) { return !o.parent_frame.empty() || !o.child_frame.empty(); }

bool has_workspace_flags(const SetOptions& o) {
  return !o.workspace_min.empty() || !o.workspace_max.empty() || !o.around.empty() || !o.around_pixels.empty();
}

json box_to_json(const AlignedBox& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

int run_set(const SetOptions& o) {
  if (!has_pose_flags(o) && !has_workspace_flags(o) && !has_frame_flags(o)) {
    throw Error("nothing to set: give the pose (--matrix, or --translation with --quaternion or the angles), "
                "the workspace (--workspace-min/--workspace-max, --workspace-around, --workspace-around-pixel) "
                "and/or the frame names (--parent-frame, --child-frame)",
                ErrorKind::kUsage);
  }
  const Target target = resolve_target(o);
  const CalibrationStore store(target.file);
  Calibration c = store.load();
  std::optional<Frame> first;
  if (target.recording) first = target.recording->read_frame(target.recording->frame_indices().front());
  const std::string checksum = first ? frame_checksum(*first) : "";

  std::string note;
  const std::optional<Eigen::Isometry3d> pose = pose_from_flags(o, c.T_world_camera, note);
  // Where the reference frames were captured: the pose being set, else the one the file already records.
  Eigen::Isometry3d T_capture = pose ? *pose : capture_pose(c);
  if (!pose && first) T_capture = known_capture_pose(c, target.file, checksum);
  const std::optional<AlignedBox> workspace = workspace_from_flags(o, target, c, T_capture);
  if (pose) {
    c.T_world_camera = *pose;
    c.recalibration.reset();  // set by hand: no recalibration produced it
  }
  if (workspace) c.workspace_world = *workspace;
  if (!o.parent_frame.empty()) c.parent_frame = o.parent_frame;
  if (!o.child_frame.empty()) c.child_frame = o.child_frame;
  // The anchor: what the pose is the capture pose of, so that every later recalibration composes from it.
  if (first) {
    c.reference = ReferenceAnchor{T_capture, checksum};
  } else if (pose && c.reference) {
    c.reference->T_world_camera = *pose;
  }

  std::optional<double> share;
  if (first && c.workspace_world) share = workspace_share(*first, c, T_capture, *c.workspace_world);
  if (!o.force) {
    check_camera_distance(c.T_world_camera, target.file.string());
    if (share) check_workspace_share(*share, target.file.string(), target.recording->directory().string());
  }
  const fs::path history_entry = store.commit(c);

  if (!first && !c.reference) {
    std::cerr << "[recal] note: " << target.file.string() << " is not a recording's calibration and records no "
              << "reference anchor; for use with recalibrate --calibration, pass --reference with the recording "
              << "its pose was taken for\n";
  }
  if (o.json) {
    json j = {{"file", target.file.string()},
              {"history_entry", history_entry.empty() ? json() : json(history_entry.string())},
              {"T_world_camera", pose_to_json(c.T_world_camera)},
              {"workspace_world", json()},
              {"workspace_share", share ? json(*share) : json()},
              {"reference", json()},
              {"parent_frame", c.parent_frame_name()},
              {"child_frame", c.child_frame_name()}};
    if (c.workspace_world) j["workspace_world"] = box_to_json(*c.workspace_world);
    if (c.reference) {
      j["reference"] = {{"T_world_camera", pose_to_json(c.reference->T_world_camera)},
                        {"frame_checksum", c.reference->frame_checksum}};
    }
    if (!note.empty()) j["note"] = note;
    print_json(j);
    return kExitSuccess;
  }
  std::cout << "set " << target.file.string();
  if (!history_entry.empty()) std::cout << " (the previous calibration is kept as " << history_entry.string() << ")";
  std::cout << "\n  T_world_camera (the camera's pose in the cell):\n" << pose_lines(c.T_world_camera, "    ");
  if (!note.empty()) std::cout << "    " << note << '\n';
  if (c.workspace_world) {
    std::cout << "  workspace_world: min " << vector_text(c.workspace_world->min) << " max "
              << vector_text(c.workspace_world->max) << " m";
    if (share) {
      std::cout << ", holding " << fixed(100 * *share, 1) << "% of the valid points of "
                << target.recording->directory().string() << "'s first frame";
    }
    std::cout << '\n';
  }
  if (has_frame_flags(o)) {
    std::cout << "  frames for robotics stacks (recal export): " << c.parent_frame_name() << " -> "
              << c.child_frame_name() << " (parent -> child)\n";
  }
  if (c.reference && first) {
    std::cout << "  reference: the pose " << target.recording->directory().string() << "'s first frame ("
              << c.reference->frame_checksum << ") was captured at; recalibrations compose from it\n";
  }
  return kExitSuccess;
}

}  // namespace

Command add_calibration_command(CLI::App& parent) {
  CLI::App* group = parent.add_subcommand("calibration", "Set up a work cell's calibration.json (see `set --help`)");
  group->require_subcommand(1);
  auto options = std::make_shared<SetOptions>();
  CLI::App* app = group->add_subcommand(
      "set",
      "Set the camera's pose in the cell (T_world_camera) and the bench's workspace box (workspace_world) in a\n"
      "calibration.json, atomically, the previous file kept in calibration_history/ beside it.\n"
      "TARGET is a recording (its calibration.json) or a calibration file. For a recording, the pose set is the one\n"
      "its frames were captured at: it is recorded with the first frame's checksum (\"reference\"), and every later\n"
      "recalibration against the recording composes from it.\n"
      "The pose: T_world_camera maps camera coordinates into the world (the bench's frame): its translation is the\n"
      "camera's position in the world [m]. Give it as --matrix (16 numbers, row by row), or as --translation with\n"
      "--quaternion (qx,qy,qz,qw) or --roll-deg/--pitch-deg/--yaw-deg (R = Rz(yaw) Ry(pitch) Rx(roll), about the\n"
      "world's axes; angles left out are 0). Given alone, --translation keeps the rotation and the rotation keeps\n"
      "the translation. A rotation typed with few decimals is refused unless --orthonormalise.\n"
      "The workspace: --workspace-min/--workspace-max (world, m), or a box around points with a margin: world\n"
      "points (--workspace-around x,y,z, repeated) or pixels of the recording's first frame (--workspace-around-pixel\n"
      "u,v, repeated; lifted through its depth and the pose).\n"
      "Refused unless --force: a camera more than 10 m from the world origin (millimetres typed as metres), and a\n"
      "workspace holding less than 5% of the first frame's valid depth points (recal info shows the share).\n"
      "The frame names (--parent-frame, --child-frame) are what `recal export` writes the pose between.\n"
      "Exit codes: 0 written, 2 bad input or usage, 1 the write failed.");
  app->add_option("target", options->target, "Recording directory or calibration.json")->required();
  app->add_option("--reference", options->reference,
                  "For a calibration file outside a recording: the recording whose frames its pose was taken at "
                  "(for the reference anchor and the workspace check)");
  app->add_option("--matrix", options->matrix, "T_world_camera as 16 numbers, row by row (last row 0,0,0,1)");
  app->add_option("--translation", options->translation, "The camera's position in the world: x,y,z [m]");
  app->add_option("--quaternion", options->quaternion, "The rotation as a unit quaternion qx,qy,qz,qw");
  app->add_option_function<double>("--roll-deg", [options](const double& v) { options->roll_deg = v; },
                                   "Rotation about the world's x axis [deg]");
  app->add_option_function<double>("--pitch-deg", [options](const double& v) { options->pitch_deg = v; },
                                   "Rotation about the world's y axis [deg]");
  app->add_option_function<double>("--yaw-deg", [options](const double& v) { options->yaw_deg = v; },
                                   "Rotation about the world's z axis [deg]");
  app->add_flag("--orthonormalise", options->orthonormalise,
                "Use the nearest rotation to a --matrix or --quaternion typed with few decimals (up to 1e-2 off)");
  app->add_option("--workspace-min", options->workspace_min, "Workspace box corner x,y,z [m, world]");
  app->add_option("--workspace-max", options->workspace_max, "Workspace box corner x,y,z [m, world]");
  app->add_option("--workspace-around", options->around, "A world point x,y,z [m] the workspace box encloses");
  app->add_option("--workspace-around-pixel", options->around_pixels,
                  "A pixel u,v of the recording's first frame whose point the workspace box encloses");
  app->add_option("--workspace-margin-m", options->margin_m,
                  "With --workspace-around(-pixel): margin added on every side of the box [m]")
      ->capture_default_str();
  app->add_option("--parent-frame", options->parent_frame,
                  "The world frame's name for robotics stacks (recal export; default world), e.g. base_link");
  app->add_option("--child-frame", options->child_frame,
                  "The camera's optical frame's name for robotics stacks (default camera_depth_optical_frame)");
  app->add_flag("--force", options->force, "Write even when the plausibility checks fail");
  app->add_flag("--json", options->json, "Machine-readable output");
  Command command;
  command.app = app;
  command.run = [options] { return run_set(*options); };
  return command;
}

}  // namespace recal::cli
