// recal export CALIBRATION --format tf2-static|urdf|easy-handeye|json: the camera's pose for robotics stacks.
#include "export.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"
#include "recal/io/calibration_io.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;

// The shortest text that reads back as the same double.
std::string number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value == 0 ? 0.0 : value);
  return std::string(buffer, result.ptr);
}

// One line of a comment: the file name with any line break (which would end the comment) replaced.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = '?';
  }
  return text;
}

struct Transform {
  std::string parent, child;
  Eigen::Vector3d translation;
  Eigen::Quaterniond rotation;  ///< unit, w >= 0
  Eigen::Vector3d rpy;          ///< fixed-axis roll, pitch, yaw [rad]
  Eigen::Isometry3d T;
};

Transform transform_of(const Calibration& c) {
  Transform t;
  t.parent = c.parent_frame_name();
  t.child = c.child_frame_name();
  t.T = c.T_world_camera;
  t.translation = t.T.translation();
  t.rotation = Eigen::Quaterniond(t.T.linear()).normalized();
  if (t.rotation.w() < 0) t.rotation.coeffs() *= -1;
  t.rpy = fixed_axis_rpy(t.T.linear());
  return t;
}

std::string direction(const Transform& t) {
  return "parent -> child, " + t.parent + " -> " + t.child + ": the pose of " + t.child + " in " + t.parent +
         " (it maps " + t.child + " coordinates into " + t.parent + ": p_" + t.parent + " = T * p_" + t.child +
         "), the calibration's T_world_camera";
}

std::vector<std::string> publisher_arguments(const Transform& t) {
  return {"--x",  number(t.translation.x()), "--y",  number(t.translation.y()), "--z",  number(t.translation.z()),
          "--qx", number(t.rotation.x()),    "--qy", number(t.rotation.y()),    "--qz", number(t.rotation.z()),
          "--qw", number(t.rotation.w()),    "--frame-id", t.parent, "--child-frame-id", t.child};
}

// A ROS 2 Python launch file (the snippet) whose header gives the same as static_transform_publisher arguments.
std::string tf2_static(const Transform& t, const std::string& source) {
  const std::vector<std::string> arguments = publisher_arguments(t);
  std::string command = "ros2 run tf2_ros static_transform_publisher";
  std::string list;
  for (const std::string& a : arguments) {
    command += " " + a;
    list += std::string(list.empty() ? "" : ", ") + "\"" + a + "\"";
  }
  std::string node = "recal_" + t.child;
  for (char& c : node) {
    if (c == '/') c = '_';
  }
  std::ostringstream s;
  s << "# recal export: the camera pose of " << one_line(source) << " as a ROS 2 static transform.\n"
    << "# Direction: " << direction(t) << ".\n"
    << "# The same from a shell:\n"
    << "#   " << command << "\n"
    << "from launch import LaunchDescription\n"
    << "from launch_ros.actions import Node\n\n\n"
    << "def generate_launch_description():\n"
    << "    return LaunchDescription([\n"
    << "        Node(\n"
    << "            package=\"tf2_ros\",\n"
    << "            executable=\"static_transform_publisher\",\n"
    << "            name=\"" << node << "\",\n"
    << "            arguments=[" << list << "],\n"
    << "        ),\n"
    << "    ])\n";
  return s.str();
}

// A URDF fixed joint between the two links. Frame names hold no '-' (calibration.hpp), so no "--" in the comment.
std::string urdf(const Transform& t) {
  std::string joint = t.parent + "_to_" + t.child;
  for (char& c : joint) {
    if (c == '/') c = '_';
  }
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n"
    << "<!-- recal export: the camera pose as a URDF fixed joint.\n"
    << "     Direction: " << direction(t) << ".\n"
    << "     origin: xyz [m], rpy [rad] fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll). -->\n"
    << "<robot name=\"recal_camera\">\n"
    << "  <link name=\"" << t.parent << "\"/>\n"
    << "  <link name=\"" << t.child << "\"/>\n"
    << "  <joint name=\"" << joint << "\" type=\"fixed\">\n"
    << "    <parent link=\"" << t.parent << "\"/>\n"
    << "    <child link=\"" << t.child << "\"/>\n"
    << "    <origin xyz=\"" << number(t.translation.x()) << " " << number(t.translation.y()) << " "
    << number(t.translation.z()) << "\" rpy=\"" << number(t.rpy.x()) << " " << number(t.rpy.y()) << " "
    << number(t.rpy.z()) << "\"/>\n"
    << "  </joint>\n"
    << "</robot>\n";
  return s.str();
}

// easy_handeye's eye-on-base calibration: the tracking (camera) base frame in the robot base frame.
std::string easy_handeye(const Transform& t, const std::string& source) {
  std::ostringstream s;
  s << "# recal export: the camera pose of " << one_line(source) << " as an easy_handeye eye-on-base calibration.\n"
    << "# Direction: " << direction(t) << ".\n"
    << "# robot_base_frame is the parent, tracking_base_frame the child; x y z [m], qx qy qz qw a unit quaternion.\n"
    << "eye_on_hand: false\n"
    << "robot_base_frame: " << t.parent << "\n"
    << "tracking_base_frame: " << t.child << "\n"
    << "transformation:\n"
    << "  x: " << number(t.translation.x()) << "\n"
    << "  y: " << number(t.translation.y()) << "\n"
    << "  z: " << number(t.translation.z()) << "\n"
    << "  qx: " << number(t.rotation.x()) << "\n"
    << "  qy: " << number(t.rotation.y()) << "\n"
    << "  qz: " << number(t.rotation.z()) << "\n"
    << "  qw: " << number(t.rotation.w()) << "\n";
  return s.str();
}

std::string plain_json(const Transform& t, const std::string& source) {
  const auto values = [](std::initializer_list<double> list) {
    nlohmann::ordered_json array = nlohmann::ordered_json::array();
    for (double v : list) array.push_back(v + 0.0);  // -0 as 0
    return array;
  };
  nlohmann::ordered_json matrix = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r) matrix.push_back(values({t.T(r, 0), t.T(r, 1), t.T(r, 2), t.T(r, 3)}));
  nlohmann::ordered_json j;
  j["format"] = "recal-transform/1";
  j["direction"] = direction(t);
  j["parent_frame"] = t.parent;
  j["child_frame"] = t.child;
  j["T_parent_child"] = matrix;
  j["translation_m"] = values({t.translation.x(), t.translation.y(), t.translation.z()});
  j["quaternion_xyzw"] = values({t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()});
  j["rpy_rad"] = values({t.rpy.x(), t.rpy.y(), t.rpy.z()});
  j["source"] = source;
  return j.dump(2) + "\n";
}

struct ExportOptions {
  std::string calibration;
  std::string format;
  std::string parent;
  std::string child;
  std::string out;
};

int run_export(const ExportOptions& o) {
  const fs::path file = fs::is_directory(o.calibration) ? fs::path(o.calibration) / "calibration.json"
                                                        : fs::path(o.calibration);
  Calibration calibration = read_calibration(file);
  if (!o.parent.empty() || !o.child.empty()) {
    if (!o.parent.empty()) calibration.parent_frame = o.parent;
    if (!o.child.empty()) calibration.child_frame = o.child;
    calibration.validate("--parent / --child");
  }
  const std::string text = export_calibration(calibration, parse_export_format(o.format), file.string());
  if (o.out.empty()) {
    std::cout << text;
  } else {
    write_file_atomically(o.out, text);
  }
  return kExitSuccess;
}

}  // namespace

std::vector<std::string> export_format_names() { return {"tf2-static", "urdf", "easy-handeye", "json"}; }

ExportFormat parse_export_format(const std::string& name) {
  if (name == "tf2-static") return ExportFormat::kTf2Static;
  if (name == "urdf") return ExportFormat::kUrdf;
  if (name == "easy-handeye") return ExportFormat::kEasyHandeye;
  if (name == "json") return ExportFormat::kJson;
  throw Error("unknown export format '" + name + "' (tf2-static, urdf, easy-handeye, json)", ErrorKind::kUsage);
}

std::string export_calibration(const Calibration& calibration, ExportFormat format, const std::string& source) {
  const Transform t = transform_of(calibration);
  switch (format) {
    case ExportFormat::kTf2Static:
      return tf2_static(t, source);
    case ExportFormat::kUrdf:
      return urdf(t);
    case ExportFormat::kEasyHandeye:
      return easy_handeye(t, source);
    case ExportFormat::kJson:
      break;
  }
  return plain_json(t, source);
}

fs::path export_path(const fs::path& calibration_file, ExportFormat format) {
  fs::path stem = calibration_file;
  if (stem.extension() == ".json") stem.replace_extension();
  const char* suffix = format == ExportFormat::kTf2Static    ? ".launch.py"
                       : format == ExportFormat::kUrdf        ? ".urdf"
                       : format == ExportFormat::kEasyHandeye ? ".easy_handeye.yaml"
                                                              : ".transform.json";
  return stem.string() + suffix;
}

Eigen::Vector3d fixed_axis_rpy(const Eigen::Matrix3d& R) {
  // Yaw first, from the first column; what is left, Rz(-yaw) R = Ry(pitch) Rx(roll), gives pitch and roll from
  // entries of order one whatever the pitch, so roll absorbs yaw's error near gimbal lock and R is rebuilt exactly.
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const Eigen::Matrix3d rest = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
  const double pitch = std::atan2(-rest(2, 0), rest(0, 0));
  const double roll = std::atan2(-rest(1, 2), rest(1, 1));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Command add_export_command(CLI::App& parent) {
  auto options = std::make_shared<ExportOptions>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "export",
      "Write a calibration's camera pose in a format robotics stacks read, from the parent frame (the world) to the\n"
      "child frame (the camera's optical frame), as ROS tf2 does: tf2-static (a ROS 2 launch file with\n"
      "static_transform_publisher, its command line in the header), urdf (a fixed joint), easy-handeye (an\n"
      "eye-on-base calibration YAML) or json. The frame names are the calibration's parent_frame and child_frame\n"
      "(default world and camera_depth_optical_frame) unless --parent / --child say otherwise.\n"
      "Exit codes: 0 written, 2 bad input or usage, 1 the output could not be written.");
  app->add_option("calibration", options->calibration, "calibration.json, or a recording directory")->required();
  app->add_option("--format", options->format, "Output format")
      ->required()
      ->check(CLI::IsMember(export_format_names()));
  app->add_option("--parent", options->parent, "Parent frame name (default: the calibration's parent_frame)");
  app->add_option("--child", options->child, "Child frame name (default: the calibration's child_frame)");
  app->add_option("--out", options->out, "Write to this file (atomically) instead of stdout");
  command.app = app;
  command.run = [options] { return run_export(*options); };
  return command;
}

}  // namespace recal::cli
