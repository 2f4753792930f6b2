// recal.Calibration, recal.Frame, recal.PointCloud and the depth helpers.
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <limits>

#include "arrays.hpp"
#include "bindings.hpp"
#include "json.hpp"
#include "recal/core/error.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace recal::python {
namespace {

using namespace pybind11::literals;

nlohmann::json json_from(const py::handle& object, const std::string& context) {
  const std::string text = py::module_::import("json").attr("dumps")(object).cast<std::string>();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(context, std::string("not valid JSON (NaN and infinity have no JSON form): ") + e.what());
  }
}

std::optional<std::string> frame_name_from(const py::handle& value) {
  if (value.is_none()) return std::nullopt;
  return value.cast<std::string>();
}

CalibrationObject make_calibration(int width, int height, double fx, double fy, double cx, double cy,
                                   double depth_scale_m, const py::object& T_world_camera,
                                   const py::object& invalid_depth_values, const py::object& depth_range_m,
                                   const py::object& workspace_world, const py::object& distortion,
                                   const py::object& parent_frame, const py::object& child_frame) {
  CalibrationObject c;
  Calibration& k = c.value;
  k.camera.width = width;
  k.camera.height = height;
  k.camera.fx = fx;
  k.camera.fy = fy;
  k.camera.cx = cx;
  k.camera.cy = cy;
  k.depth_scale_m = depth_scale_m;
  if (!T_world_camera.is_none()) k.T_world_camera = pose_from(T_world_camera, "T_world_camera");
  if (!invalid_depth_values.is_none()) k.invalid_depth_values = invalid_depth_values.cast<std::vector<std::uint16_t>>();
  if (!depth_range_m.is_none()) k.depth_range_m = depth_range_m.cast<std::pair<double, double>>();
  if (!workspace_world.is_none()) {
    const auto corners = workspace_world.cast<std::pair<py::object, py::object>>();
    k.workspace_world = AlignedBox{vector3_from(corners.first, "workspace_world min"),
                                   vector3_from(corners.second, "workspace_world max")};
  }
  if (!distortion.is_none()) {
    nlohmann::json d = json_from(distortion, "distortion");
    d["model"] = "brown_conrady";
    nlohmann::json j = calibration_to_json(k);
    j["camera"]["distortion"] = d;
    k.camera.distortion = calibration_from_json(j, "distortion").camera.distortion;
  }
  k.parent_frame = frame_name_from(parent_frame);
  k.child_frame = frame_name_from(child_frame);
  k.validate("Calibration");
  return c;
}

py::object optional_json(bool present, const nlohmann::json& j, const char* key) {
  return present ? to_python(j.at(key)) : py::object(py::none());
}

void bind_calibration(py::module_& m) {
  py::class_<CalibrationObject>(m, "Calibration",
                                "The camera model and extrinsic of one depth + IR camera in its work cell: what "
                                "calibration.json holds (docs/FORMATS.md). T_world_camera maps camera coordinates "
                                "[m] into the world (bench) frame.")
      .def(py::init(&make_calibration), "width"_a, "height"_a, "fx"_a, "fy"_a, "cx"_a, "cy"_a, py::kw_only(),
           "depth_scale_m"_a = 0.001, "T_world_camera"_a = py::none(), "invalid_depth_values"_a = py::none(),
           "depth_range_m"_a = py::none(), "workspace_world"_a = py::none(), "distortion"_a = py::none(),
           "parent_frame"_a = py::none(), "child_frame"_a = py::none(),
           "A pinhole camera of width x height pixels (focal lengths and principal point in pixels), depth in units "
           "of depth_scale_m [m], posed at T_world_camera (default identity). distortion: a dict of Brown-Conrady "
           "k1 k2 p1 p2 k3 (and k4 k5 k6). workspace_world: (min, max) corners of the bench box [m, world]. "
           "Raises recal.BadInputError for values that cannot be used.")
      .def_static(
          "load",
          [](const std::string& path) { return CalibrationObject{read_calibration(path), path}; }, "path"_a,
          "Reads and validates calibration.json; raises recal.BadInputError naming the file and the field.")
      .def(
          "save", [](const CalibrationObject& c, const std::string& path) { write_calibration(path, c.value); },
          "path"_a,
          "Validates, then replaces `path` atomically (temporary file, fsync, rename). The previous file is not "
          "kept: write an updated calibration with Recalibrator.write_calibration to keep its history.")
      .def_static(
          "from_dict",
          [](const py::dict& d, const std::string& context) {
            return CalibrationObject{calibration_from_json(json_from(d, context), context), ""};
          },
          "calibration"_a, "context"_a = "calibration",
          "A calibration from the dict form of calibration.json (as to_dict gives), fully validated.")
      .def(
          "to_dict", [](const CalibrationObject& c) { return to_python(calibration_to_json(c.value)); },
          "The calibration as calibration.json holds it (a dict).")
      .def("validate", [](const CalibrationObject& c) { c.value.validate(c.file.empty() ? "Calibration" : c.file); },
           "Raises recal.BadInputError for any value that cannot be used.")
      .def("copy", [](const CalibrationObject& c) { return CalibrationObject{c.value, c.file}; })
      .def_property_readonly(
          "file", [](const CalibrationObject& c) { return c.file.empty() ? py::object(py::none()) : py::str(c.file); },
          "The file it was loaded from, or None.")
      .def_property(
          "width", [](const CalibrationObject& c) { return c.value.camera.width; },
          [](CalibrationObject& c, int v) { c.value.camera.width = v; }, "[px]")
      .def_property(
          "height", [](const CalibrationObject& c) { return c.value.camera.height; },
          [](CalibrationObject& c, int v) { c.value.camera.height = v; }, "[px]")
      .def_property(
          "fx", [](const CalibrationObject& c) { return c.value.camera.fx; },
          [](CalibrationObject& c, double v) { c.value.camera.fx = v; }, "focal length [px]")
      .def_property(
          "fy", [](const CalibrationObject& c) { return c.value.camera.fy; },
          [](CalibrationObject& c, double v) { c.value.camera.fy = v; }, "focal length [px]")
      .def_property(
          "cx", [](const CalibrationObject& c) { return c.value.camera.cx; },
          [](CalibrationObject& c, double v) { c.value.camera.cx = v; }, "principal point [px]")
      .def_property(
          "cy", [](const CalibrationObject& c) { return c.value.camera.cy; },
          [](CalibrationObject& c, double v) { c.value.camera.cy = v; }, "principal point [px]")
      .def_property_readonly(
          "K",
          [](const CalibrationObject& c) {
            Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
            K(0, 0) = c.value.camera.fx;
            K(1, 1) = c.value.camera.fy;
            K(0, 2) = c.value.camera.cx;
            K(1, 2) = c.value.camera.cy;
            return to_numpy(Eigen::MatrixXd(K));
          },
          "The 3x3 camera matrix [px].")
      .def_property_readonly(
          "distortion",
          [](const CalibrationObject& c) { return to_python(intrinsics_to_json(c.value.camera)["distortion"]); },
          "Brown-Conrady coefficients (a dict: k1 k2 p1 p2 k3, and k4 k5 k6 when used).")
      .def_property(
          "depth_scale_m", [](const CalibrationObject& c) { return c.value.depth_scale_m; },
          [](CalibrationObject& c, double v) { c.value.depth_scale_m = v; }, "metres per raw depth unit")
      .def_property(
          "invalid_depth_values", [](const CalibrationObject& c) { return c.value.invalid_depth_values; },
          [](CalibrationObject& c, std::vector<std::uint16_t> v) { c.value.invalid_depth_values = std::move(v); },
          "raw depth codes meaning 'no measurement'")
      .def_property(
          "depth_range_m", [](const CalibrationObject& c) { return c.value.depth_range_m; },
          [](CalibrationObject& c, std::optional<std::pair<double, double>> v) { c.value.depth_range_m = v; },
          "(near, far) sensor range [m], or None")
      .def_property(
          "T_world_camera", [](const CalibrationObject& c) { return to_numpy(c.value.T_world_camera); },
          [](CalibrationObject& c, const py::object& T) { c.value.T_world_camera = pose_from(T, "T_world_camera"); },
          "The camera's pose in the world frame (4x4, maps camera coordinates [m] into the world).")
      .def_property(
          "workspace_world",
          [](const CalibrationObject& c) -> py::object {
            if (!c.value.workspace_world) return py::none();
            return py::make_tuple(to_numpy(c.value.workspace_world->min), to_numpy(c.value.workspace_world->max));
          },
          [](CalibrationObject& c, const py::object& box) {
            if (box.is_none()) {
              c.value.workspace_world.reset();
              return;
            }
            const auto corners = box.cast<std::pair<py::object, py::object>>();
            c.value.workspace_world = AlignedBox{vector3_from(corners.first, "workspace_world min"),
                                                 vector3_from(corners.second, "workspace_world max")};
          },
          "(min, max) corners of the bench box in the world frame [m], or None")
      .def_property(
          "keypoint_detector", [](const CalibrationObject& c) { return c.value.keypoint_detector; },
          [](CalibrationObject& c, std::optional<std::string> v) { c.value.keypoint_detector = std::move(v); },
          "the IR keypoint detector chosen for this cell, or None")
      .def_property(
          "tolerance",
          [](const CalibrationObject& c) -> py::object {
            if (!c.value.tolerance) return py::none();
            return py::make_tuple(c.value.tolerance->translation_m, c.value.tolerance->rotation_deg);
          },
          [](CalibrationObject& c, std::optional<std::pair<double, double>> v) {
            if (v) {
              c.value.tolerance = PoseTolerance{v->first, v->second};
            } else {
              c.value.tolerance.reset();
            }
          },
          "(translation_m, rotation_deg) the cell needs, or None (1 mm, 0.05 deg)")
      .def_property(
          "parent_frame", [](const CalibrationObject& c) { return c.value.parent_frame_name(); },
          [](CalibrationObject& c, const py::object& v) { c.value.parent_frame = frame_name_from(v); },
          "The parent frame of T_world_camera for robotics stacks (tf2, URDF); default 'world' (None restores it).")
      .def_property(
          "child_frame", [](const CalibrationObject& c) { return c.value.child_frame_name(); },
          [](CalibrationObject& c, const py::object& v) { c.value.child_frame = frame_name_from(v); },
          "The child (camera optical) frame; default 'camera_depth_optical_frame' (None restores it).")
      .def_property_readonly(
          "reference",
          [](const CalibrationObject& c) {
            return optional_json(c.value.reference.has_value(), calibration_to_json(c.value), "reference");
          },
          "The pose the reference frames were captured at and their checksum (a dict), or None.")
      .def_property_readonly(
          "recalibration",
          [](const CalibrationObject& c) {
            return optional_json(c.value.recalibration.has_value(), calibration_to_json(c.value), "recalibration");
          },
          "What produced T_world_camera (a dict), or None for a calibration that was never recalibrated.")
      .def("__repr__", [](const CalibrationObject& c) {
        return "recal.Calibration(" + describe_camera(c.value.camera) + (c.file.empty() ? "" : ", file " + c.file) +
               ")";
      });
}

Frame make_frame(const py::object& depth, const py::object& ir, const py::object& color, int index,
                 double timestamp_s) {
  Frame f;
  f.index = index;
  f.timestamp_s = timestamp_s;
  f.depth = image16_from(depth, "depth");
  if (!ir.is_none()) {
    f.ir = image16_from(ir, "ir");
    if (!f.ir->same_size(f.depth)) throw Error("ir must have the depth image's shape", ErrorKind::kBadInput);
  }
  if (!color.is_none()) {
    f.color = color_from(color, "color");
    if (!f.color->same_size(f.depth)) throw Error("color must have the depth image's shape", ErrorKind::kBadInput);
  }
  return f;
}

void bind_frame(py::module_& m) {
  py::class_<Frame>(m, "Frame",
                    "One capture: raw depth (uint16, units of the calibration's depth_scale_m), and the IR (uint16) "
                    "and colour (uint8, H x W x 3) taken with it when there are any. The arrays are views of the "
                    "frame's own pixels (no copy).")
      .def(py::init(&make_frame), "depth"_a, "ir"_a = py::none(), "color"_a = py::none(), py::kw_only(),
           "index"_a = 0, "timestamp_s"_a = 0.0, "Copies the arrays into a frame (ir and color: depth's shape).")
      .def_property_readonly(
          "depth",
          [](py::object self) {
            Frame& f = self.cast<Frame&>();
            return view(f.depth.pixels.data(), f.depth.height, f.depth.width, 1, self);
          },
          "(H, W) uint16 raw depth; 0 (and the calibration's invalid codes) = no measurement")
      .def_property_readonly(
          "ir",
          [](py::object self) -> py::object {
            Frame& f = self.cast<Frame&>();
            if (!f.ir) return py::none();
            return view(f.ir->pixels.data(), f.ir->height, f.ir->width, 1, self);
          },
          "(H, W) uint16 infrared amplitude, or None")
      .def_property_readonly(
          "color",
          [](py::object self) -> py::object {
            Frame& f = self.cast<Frame&>();
            if (!f.color) return py::none();
            return view(reinterpret_cast<std::uint8_t*>(f.color->pixels.data()), f.color->height, f.color->width, 3,
                        self);
          },
          "(H, W, 3) uint8 colour registered to depth, or None")
      .def_readwrite("index", &Frame::index, "the frame's number in its recording")
      .def_readwrite("timestamp_s", &Frame::timestamp_s, "[s], 0 when unknown")
      .def_property_readonly("width", [](const Frame& f) { return f.depth.width; })
      .def_property_readonly("height", [](const Frame& f) { return f.depth.height; })
      .def("checksum", &frame_checksum,
           "'fnv1a64:' and 16 hex digits of the depth and IR pixels (what a calibration's reference anchor names).")
      .def("__repr__", [](const Frame& f) {
        return "recal.Frame(index " + std::to_string(f.index) + ", " + std::to_string(f.depth.width) + "x" +
               std::to_string(f.depth.height) + (f.ir ? ", ir" : "") + (f.color ? ", color" : "") + ")";
      });
}

void bind_point_cloud(py::module_& m) {
  py::class_<PointCloud>(m, "PointCloud",
                         "Points [m] with optional normals, colours and intensities, read from a PCD or PLY file. "
                         "The arrays are views of the cloud's own storage (no copy).")
      .def_property_readonly(
          "points",
          [](py::object self) {
            PointCloud& c = self.cast<PointCloud&>();
            return view(reinterpret_cast<float*>(c.points.data()), static_cast<int>(c.size()), 3, 1, self);
          },
          "(N, 3) float32 [m]")
      .def_property_readonly(
          "normals",
          [](py::object self) -> py::object {
            PointCloud& c = self.cast<PointCloud&>();
            if (!c.has_normals()) return py::none();
            return view(reinterpret_cast<float*>(c.normals.data()), static_cast<int>(c.size()), 3, 1, self);
          },
          "(N, 3) float32 unit normals, or None")
      .def_property_readonly(
          "colors",
          [](py::object self) -> py::object {
            PointCloud& c = self.cast<PointCloud&>();
            if (!c.has_colors()) return py::none();
            return view(reinterpret_cast<std::uint8_t*>(c.colors.data()), static_cast<int>(c.size()), 3, 1, self);
          },
          "(N, 3) uint8 RGB, or None")
      .def_property_readonly(
          "intensities",
          [](py::object self) -> py::object {
            PointCloud& c = self.cast<PointCloud&>();
            if (!c.has_intensities()) return py::none();
            return py::array_t<float>(static_cast<py::ssize_t>(c.size()), c.intensities.data(), self);
          },
          "(N,) float32, or None")
      .def("__len__", &PointCloud::size)
      .def("__repr__", [](const PointCloud& c) {
        return "recal.PointCloud(" + std::to_string(c.size()) + " points" + (c.has_normals() ? ", normals" : "") +
               (c.has_colors() ? ", colors" : "") + (c.has_intensities() ? ", intensities" : "") + ")";
      });

  m.def(
      "read_point_cloud",
      [](const std::string& path) {
        PointCloud cloud = read_point_cloud(path);
        return cloud.organized() ? drop_invalid(cloud) : cloud;
      },
      "path"_a,
      "Reads a .pcd or .ply file (docs/FORMATS.md). An organized cloud's invalid points are dropped. Raises "
      "recal.BadInputError naming the file for a malformed one.");
  m.def(
      "write_point_cloud",
      [](const std::string& path, const py::object& points, const py::object& normals) {
        PointCloud cloud;
        cloud.points = points_from(points, "points", true);
        cloud.width = cloud.points.size();
        if (!normals.is_none()) cloud.normals = normals_from(normals, "normals", cloud.points.size());
        write_point_cloud(path, cloud);
      },
      "path"_a, "points"_a, "normals"_a = py::none(),
      "Writes points [m] (and normals) as .pcd (binary) or .ply (binary little-endian) by the extension.");
}

void bind_depth(py::module_& m) {
  m.def(
      "depth_m",
      [](const py::object& depth, const CalibrationObject& calibration) {
        return depth_in_metres(image16_from(depth, "depth"), calibration.value);
      },
      "depth"_a, "calibration"_a,
      "Raw depth (uint16) as float32 metres, NaN where there is no measurement (invalid codes, outside "
      "depth_range_m).");
  m.def(
      "backproject",
      [](const py::object& depth, const CalibrationObject& calibration, const py::object& T) {
        const Image<std::uint16_t> raw = image16_from(depth, "depth");
        const Eigen::Isometry3d pose = T.is_none() ? Eigen::Isometry3d::Identity() : pose_from(T, "T");
        PointCloud cloud;
        {
          py::gil_scoped_release unlocked;
          Backprojector(calibration.value).backproject(raw, pose, cloud);
        }
        return adopt<float>(std::move(cloud.points), {raw.height, raw.width, 3});
      },
      "depth"_a, "calibration"_a, "T"_a = py::none(),
      "The organized cloud of a raw depth image: (H, W, 3) float32 [m] in the camera frame (or mapped by T, e.g. "
      "calibration.T_world_camera), NaN where there is no measurement; distortion removed. "
      "points[numpy.isfinite(points[..., 2])] gives the (N, 3) valid points.");
}

}  // namespace

py::array_t<float> depth_in_metres(const Image<std::uint16_t>& raw, const Calibration& c) {
  std::vector<float> table(65536);
  for (std::size_t code = 0; code < table.size(); ++code) {
    table[code] = c.is_valid_depth(static_cast<std::uint16_t>(code))
                      ? static_cast<float>(static_cast<double>(code) * c.depth_scale_m)
                      : std::numeric_limits<float>::quiet_NaN();
  }
  std::vector<float> metres(raw.pixels.size());
  for (std::size_t i = 0; i < metres.size(); ++i) metres[i] = table[raw.pixels[i]];
  return adopt<float>(std::move(metres), {raw.height, raw.width});
}

void bind_core(py::module_& m) {
  bind_calibration(m);
  bind_frame(m);
  bind_point_cloud(m);
  bind_depth(m);
}

}  // namespace recal::python
