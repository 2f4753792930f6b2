#include "recal/io/calibration_io.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "json_fields.hpp"
#include "pose_json.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/atomic_file.hpp"

namespace recal {
namespace {

using nlohmann::json;
using namespace io_detail;

constexpr const char* kFormat = "recal-calibration/1";

Distortion parse_distortion(const json& j, const std::string& context) {
  require_object(j, "camera.distortion", context);
  refuse_unknown_fields(j, {"model", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"}, "camera.distortion.", context);
  if (const auto model = j.find("model"); model != j.end()) {
    const std::string name = string_value(*model, "camera.distortion.model", context);
    if (name != "brown_conrady") {
      throw Error(context, "camera.distortion.model must be \"brown_conrady\", got \"" + name + "\"");
    }
  }
  Distortion d;
  auto required = [&](const char* key) {
    return finite_number(require_field(j, key, std::string("camera.distortion.") + key, context),
                         std::string("camera.distortion.") + key, context);
  };
  auto optional = [&](const char* key) {
    const auto it = j.find(key);
    return it == j.end() ? 0.0 : finite_number(*it, std::string("camera.distortion.") + key, context);
  };
  d.k1 = required("k1");
  d.k2 = required("k2");
  d.p1 = required("p1");
  d.p2 = required("p2");
  d.k3 = required("k3");
  d.k4 = optional("k4");
  d.k5 = optional("k5");
  d.k6 = optional("k6");
  return d;
}

Intrinsics parse_camera(const json& j, const std::string& context) {
  require_object(j, "camera", context);
  refuse_unknown_fields(j, {"model", "width", "height", "fx", "fy", "cx", "cy", "distortion"}, "camera.", context);
  if (const auto model = j.find("model"); model != j.end()) {
    const std::string name = string_value(*model, "camera.model", context);
    if (name != "pinhole") throw Error(context, "camera.model must be \"pinhole\", got \"" + name + "\"");
  }
  Intrinsics k;
  auto number = [&](const char* key) {
    const std::string field = std::string("camera.") + key;
    return finite_number(require_field(j, key, field, context), field, context);
  };
  auto size = [&](const char* key) {
    const std::string field = std::string("camera.") + key;
    return static_cast<int>(integer(require_field(j, key, field, context), field, context, 1, 1 << 16));
  };
  k.width = size("width");
  k.height = size("height");
  k.fx = number("fx");
  k.fy = number("fy");
  k.cx = number("cx");
  k.cy = number("cy");
  if (const auto d = j.find("distortion"); d != j.end()) k.distortion = parse_distortion(*d, context);
  k.validate(context);
  return k;
}

json distortion_to_json(const Distortion& d) {
  json j = {{"model", "brown_conrady"}, {"k1", d.k1}, {"k2", d.k2}, {"p1", d.p1}, {"p2", d.p2}, {"k3", d.k3}};
  // The rational terms appear only when used, so a plain Brown–Conrady file stays as DESIGN.md shows it.
  if (d.k4 != 0 || d.k5 != 0 || d.k6 != 0) {
    j["k4"] = d.k4;
    j["k5"] = d.k5;
    j["k6"] = d.k6;
  }
  return j;
}

json vector_to_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

ReferenceAnchor parse_reference(const json& j, const std::string& context) {
  require_object(j, "reference", context);
  refuse_unknown_fields(j, {"T_world_camera", "frame_checksum"}, "reference.", context);
  ReferenceAnchor anchor;
  anchor.T_world_camera = parse_pose(require_field(j, "T_world_camera", "reference.T_world_camera", context),
                                     "reference.T_world_camera", context);
  anchor.frame_checksum =
      string_value(require_field(j, "frame_checksum", "reference.frame_checksum", context), "reference.frame_checksum",
                   context);
  return anchor;
}

RecalibrationRecord parse_recalibration(const json& j, const std::string& context) {
  require_object(j, "recalibration", context);
  refuse_unknown_fields(j,
                        {"reference_recording", "current_recording", "current_frame", "current_frame_checksum",
                         "T_reference_current", "reference_recaptured"},
                        "recalibration.", context);
  RecalibrationRecord r;
  auto text = [&](const char* key) {
    const std::string field = std::string("recalibration.") + key;
    return string_value(require_field(j, key, field, context), field, context);
  };
  r.reference_recording = text("reference_recording");
  r.current_recording = text("current_recording");
  r.current_frame = static_cast<int>(integer(require_field(j, "current_frame", "recalibration.current_frame", context),
                                             "recalibration.current_frame", context, 0, 1 << 30));
  r.current_frame_checksum = text("current_frame_checksum");
  r.T_reference_current =
      parse_pose(require_field(j, "T_reference_current", "recalibration.T_reference_current", context),
                 "recalibration.T_reference_current", context);
  if (const auto it = j.find("reference_recaptured"); it != j.end()) {
    if (!it->is_boolean()) throw Error(context, "recalibration.reference_recaptured must be true or false");
    r.reference_recaptured = it->get<bool>();
  }
  return r;
}

}  // namespace

namespace io_detail {

Eigen::Isometry3d parse_pose(const json& j, const std::string& field, const std::string& context) {
  if (!j.is_array() || j.size() != 4) {
    throw Error(context, field + " must be a 4x4 matrix (an array of 4 rows of 4 numbers)");
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const json& row = j[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4) {
      throw Error(context, field + " row " + std::to_string(r) + " must be an array of 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      M(r, c) = finite_number(row[static_cast<std::size_t>(c)],
                              field + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", context);
    }
  }
  if (!is_rigid(M)) {
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    throw Error(context, field + " is not a rigid transform (need an orthonormal rotation with det +1 within 1e-6 and "
                                 "last row 0 0 0 1; |R^T R - I| = " +
                             std::to_string(orthogonality) + ", det R = " + std::to_string(R.determinant()) + ")");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

Eigen::Vector3d parse_vector3(const json& j, const std::string& field, const std::string& context) {
  if (!j.is_array() || j.size() != 3) throw Error(context, field + " must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    v[i] = finite_number(j[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]", context);
  }
  return v;
}

}  // namespace io_detail


Eigen::Isometry3d pose_from_json(const json& j, const std::string& context) {
  return parse_pose(j, "pose", context);
}

json pose_to_json(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back(json::array({M(r, 0), M(r, 1), M(r, 2), M(r, 3)}));
  return rows;
}

Calibration calibration_from_json(const json& j, const std::string& context) {
  require_object(j, "the calibration", context);
  const std::string format = string_value(require_field(j, "format", "format", context), "format", context);
  if (format != kFormat) {
    throw Error(context, "unknown format \"" + format + "\" (this version of recal reads \"" + kFormat + "\")");
  }
  refuse_unknown_fields(j,
                        {"format", "camera", "depth_scale_m", "invalid_depth_values", "depth_range_m", "depth_noise_mm",
                         "T_world_camera", "workspace_world", "keypoint_detector", "tolerance", "reference",
                         "recalibration", "parent_frame", "child_frame"},
                        "", context);
  Calibration c;
  c.camera = parse_camera(require_field(j, "camera", "camera", context), context);
  c.depth_scale_m = finite_number(require_field(j, "depth_scale_m", "depth_scale_m", context), "depth_scale_m", context);
  if (c.depth_scale_m <= 0) throw Error(context, "depth_scale_m must be positive");
  if (const auto it = j.find("invalid_depth_values"); it != j.end()) {
    if (!it->is_array()) throw Error(context, "invalid_depth_values must be an array of integers in [0, 65535]");
    c.invalid_depth_values.clear();
    for (std::size_t i = 0; i < it->size(); ++i) {
      c.invalid_depth_values.push_back(static_cast<std::uint16_t>(
          integer((*it)[i], "invalid_depth_values[" + std::to_string(i) + "]", context, 0, 65535)));
    }
  }
  if (const auto it = j.find("depth_range_m"); it != j.end()) {
    if (!it->is_array() || it->size() != 2) throw Error(context, "depth_range_m must be [near, far] in metres");
    c.depth_range_m = std::make_pair(finite_number((*it)[0], "depth_range_m[0]", context),
                                     finite_number((*it)[1], "depth_range_m[1]", context));
  }
  if (const auto it = j.find("depth_noise_mm"); it != j.end()) {
    if (!it->is_array() || it->size() != 3) {
      throw Error(context, "depth_noise_mm must be [a, b, c] with sigma_z [mm] = a + b z + c z^2 (z in metres)");
    }
    c.depth_noise = {finite_number((*it)[0], "depth_noise_mm[0]", context),
                     finite_number((*it)[1], "depth_noise_mm[1]", context),
                     finite_number((*it)[2], "depth_noise_mm[2]", context)};
  }
  c.T_world_camera = parse_pose(require_field(j, "T_world_camera", "T_world_camera", context), "T_world_camera", context);
  if (const auto it = j.find("workspace_world"); it != j.end()) {
    require_object(*it, "workspace_world", context);
    refuse_unknown_fields(*it, {"min", "max"}, "workspace_world.", context);
    AlignedBox box;
    box.min = parse_vector3(require_field(*it, "min", "workspace_world.min", context), "workspace_world.min", context);
    box.max = parse_vector3(require_field(*it, "max", "workspace_world.max", context), "workspace_world.max", context);
    c.workspace_world = box;
  }
  if (const auto it = j.find("keypoint_detector"); it != j.end()) {
    c.keypoint_detector = string_value(*it, "keypoint_detector", context);
    if (c.keypoint_detector->empty()) throw Error(context, "keypoint_detector must not be empty");
  }
  if (const auto it = j.find("tolerance"); it != j.end()) {
    require_object(*it, "tolerance", context);
    refuse_unknown_fields(*it, {"translation_m", "rotation_deg"}, "tolerance.", context);
    PoseTolerance tolerance;
    tolerance.translation_m = finite_number(require_field(*it, "translation_m", "tolerance.translation_m", context),
                                            "tolerance.translation_m", context);
    tolerance.rotation_deg = finite_number(require_field(*it, "rotation_deg", "tolerance.rotation_deg", context),
                                           "tolerance.rotation_deg", context);
    c.tolerance = tolerance;
  }
  if (const auto it = j.find("reference"); it != j.end()) c.reference = parse_reference(*it, context);
  if (const auto it = j.find("recalibration"); it != j.end()) c.recalibration = parse_recalibration(*it, context);
  if (const auto it = j.find("parent_frame"); it != j.end()) c.parent_frame = string_value(*it, "parent_frame", context);
  if (const auto it = j.find("child_frame"); it != j.end()) c.child_frame = string_value(*it, "child_frame", context);
  c.validate(context);
  return c;
}

json intrinsics_to_json(const Intrinsics& k) {
  return {{"model", "pinhole"}, {"width", k.width}, {"height", k.height},
          {"fx", k.fx},         {"fy", k.fy},       {"cx", k.cx},
          {"cy", k.cy},         {"distortion", distortion_to_json(k.distortion)}};
}

std::string describe_camera(const Intrinsics& k) {
  char buffer[200];
  const Distortion& d = k.distortion;
  const char* distortion = d.is_zero() ? "no distortion"
                           : (d.k4 != 0 || d.k5 != 0 || d.k6 != 0) ? "rational Brown-Conrady distortion"
                                                                   : "Brown-Conrady distortion";
  std::snprintf(buffer, sizeof buffer, "%dx%d px, fx %.2f fy %.2f cx %.2f cy %.2f, %s", k.width, k.height, k.fx, k.fy,
                k.cx, k.cy, distortion);
  return buffer;
}

json calibration_to_json(const Calibration& c) {
  json j = {{"format", kFormat},
            {"camera", intrinsics_to_json(c.camera)},
            {"depth_scale_m", c.depth_scale_m},
            {"invalid_depth_values", c.invalid_depth_values},
            {"T_world_camera", pose_to_json(c.T_world_camera)}};
  if (c.depth_range_m) j["depth_range_m"] = json::array({c.depth_range_m->first, c.depth_range_m->second});
  if (c.depth_noise != DepthNoiseModel{}) {
    j["depth_noise_mm"] = json::array({c.depth_noise.a_mm, c.depth_noise.b_mm_per_m, c.depth_noise.c_mm_per_m2});
  }
  if (c.workspace_world) {
    j["workspace_world"] = {{"min", vector_to_json(c.workspace_world->min)},
                            {"max", vector_to_json(c.workspace_world->max)}};
  }
  if (c.keypoint_detector) j["keypoint_detector"] = *c.keypoint_detector;
  if (c.tolerance) {
    j["tolerance"] = {{"translation_m", c.tolerance->translation_m}, {"rotation_deg", c.tolerance->rotation_deg}};
  }
  if (c.reference) {
    j["reference"] = {{"T_world_camera", pose_to_json(c.reference->T_world_camera)},
                      {"frame_checksum", c.reference->frame_checksum}};
  }
  if (c.recalibration) {
    const RecalibrationRecord& r = *c.recalibration;
    j["recalibration"] = {{"reference_recording", r.reference_recording},
                          {"current_recording", r.current_recording},
                          {"current_frame", r.current_frame},
                          {"current_frame_checksum", r.current_frame_checksum},
                          {"T_reference_current", pose_to_json(r.T_reference_current)},
                          {"reference_recaptured", r.reference_recaptured}};
  }
  if (c.parent_frame) j["parent_frame"] = *c.parent_frame;
  if (c.child_frame) j["child_frame"] = *c.child_frame;
  return j;
}

Calibration read_calibration(const std::filesystem::path& file) {
  return calibration_from_json(read_json_file(file), file.string());
}

void write_calibration(const std::filesystem::path& file, const Calibration& calibration) {
  // Refuse to write what could not be read back.
  calibration.validate(file.string());
  write_file_atomically(file, pretty_json(calibration_to_json(calibration)));
}

}  // namespace recal
