#include "recal/sim/scene_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/random.hpp"

namespace recal::sim {
namespace {

using nlohmann::json;

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A view of one JSON object with the path that leads to it, so every error names its field.
class Reader {
 public:
  Reader(const json& value, std::string path, const std::string& file)
      : value_(value), path_(std::move(path)), file_(file) {}

  const json& value() const { return value_; }
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(file_, (key.empty() ? (path_.empty() ? std::string("document") : path_) : field(key)) + " " + what);
  }

  void expect_object() const {
    if (!value_.is_object()) fail("", "must be a JSON object");
  }
  void allow_only(std::initializer_list<const char*> keys) const {
    for (auto it = value_.begin(); it != value_.end(); ++it) {
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; })) {
        std::vector<std::string> names(keys.begin(), keys.end());
        fail(it.key(), "is not a known field here (known: " + join(names) + ")");
      }
    }
  }
  bool has(const char* key) const { return value_.contains(key) && !value_.at(key).is_null(); }
  Reader child(const char* key) const {
    Reader r(value_.at(key), field(key), file_);
    return r;
  }

  double number(const char* key, double fallback, double lo, double hi, const char* unit = "") const {
    if (!has(key)) return fallback;
    return number_value(key, lo, hi, unit);
  }
  double required_number(const char* key, double lo, double hi, const char* unit = "") const {
    if (!has(key)) fail(key, "is required");
    return number_value(key, lo, hi, unit);
  }
  bool boolean(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    if (!value_.at(key).is_boolean()) fail(key, "must be true or false");
    return value_.at(key).get<bool>();
  }
  std::string string(const char* key, const std::string& fallback) const {
    if (!has(key)) return fallback;
    if (!value_.at(key).is_string()) fail(key, "must be a string");
    return value_.at(key).get<std::string>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const char* key, const Eigen::Matrix<double, N, 1>& fallback, double lo,
                                     double hi, const char* unit, bool required = false) const {
    if (!has(key)) {
      if (required) fail(key, "is required");
      return fallback;
    }
    const json& a = value_.at(key);
    Eigen::Matrix<double, N, 1> out;
    const std::string expected = "must be an array of " + std::to_string(N) + " numbers in [" + format(lo) + ", " +
                                 format(hi) + "]" + (unit[0] ? std::string(" ") + unit : std::string());
    if (!a.is_array() || a.size() != static_cast<std::size_t>(N)) fail(key, expected);
    for (int k = 0; k < N; ++k) {
      if (!a[static_cast<std::size_t>(k)].is_number()) fail(key, expected);
      out[k] = a[static_cast<std::size_t>(k)].get<double>();
      if (!std::isfinite(out[k]) || out[k] < lo || out[k] > hi) fail(key, expected);
    }
    return out;
  }

  static std::string format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

 private:
  double number_value(const char* key, double lo, double hi, const char* unit) const {
    const json& v = value_.at(key);
    const double x = v.is_number() ? v.get<double>() : std::nan("");
    if (!v.is_number() || !std::isfinite(x) || x < lo || x > hi) {
      fail(key, "must be a number in [" + format(lo) + ", " + format(hi) + "]" +
                    (unit[0] ? std::string(" ") + unit : std::string()));
    }
    return x;
  }

  const json& value_;
  std::string path_;
  const std::string& file_;
};

// Material: a preset name, or an object {preset, pattern, albedo, ink, paper, scale, density, angle_deg, seed}.
// `explicit_seed` tells whether the description fixed the seed (otherwise the caller derives one per surface).
Material read_material(const Reader& parent, const char* key, const std::string& fallback_preset,
                       bool& explicit_seed) {
  explicit_seed = false;
  Material m;
  material_preset(fallback_preset, m);
  if (!parent.has(key)) return m;
  const json& v = parent.value().at(key);
  if (v.is_string()) {
    if (!material_preset(v.get<std::string>(), m)) {
      parent.fail(key, "names no material preset (known: " + join(material_preset_names()) + ")");
    }
    return m;
  }
  const Reader r = parent.child(key);
  if (!v.is_object()) r.fail("", "must be a preset name or an object");
  r.allow_only({"preset", "pattern", "albedo", "ink", "paper", "scale", "density", "angle_deg", "seed"});
  if (r.has("preset")) {
    const std::string preset = r.string("preset", "");
    if (!material_preset(preset, m)) r.fail("preset", "names no material preset (known: " + join(material_preset_names()) + ")");
  }
  if (r.has("pattern")) {
    const std::string pattern = r.string("pattern", "");
    if (!pattern_from_name(pattern, m.pattern)) r.fail("pattern", "must be one of: " + join(pattern_names()));
  }
  m.albedo = r.number("albedo", m.albedo, 0.0, 2.0);
  m.ink = r.number("ink", m.ink, 0.0, 2.0);
  m.paper = r.number("paper", m.paper, 0.0, 2.0);
  m.scale_m = r.number("scale", m.scale_m, 1e-4, 10.0, "[m]");
  m.density = r.number("density", m.density, 0.0, 1.0);
  m.angle_rad = deg_to_rad(r.number("angle_deg", rad_to_deg(m.angle_rad), -360.0, 360.0, "[deg]"));
  if (r.has("seed")) {
    m.seed = static_cast<std::uint32_t>(r.number("seed", 0, 0, 4294967295.0));
    explicit_seed = true;
  }
  return m;
}

Material read_material(const Reader& parent, const char* key, const std::string& fallback_preset) {
  bool ignored = false;
  return read_material(parent, key, fallback_preset, ignored);
}

Part make_part(const Shape& shape, const Eigen::Vector3d& position, const Material& material,
               const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  Part p;
  p.shape = shape;
  p.T_object_part.linear() = rotation;
  p.T_object_part.translation() = position;
  p.material = material;
  return p;
}

Eigen::Matrix3d rotation_y(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

// An open container: bottom and four walls of thickness `wall`.
void add_container(std::vector<Part>& parts, const Eigen::Vector3d& size, double wall, const Material& material) {
  const double sx = size.x(), sy = size.y(), sz = size.z();
  parts.push_back(make_part(Shape::box({0.5 * sx, 0.5 * sy, 0.5 * wall}), {0, 0, 0.5 * wall}, material));
  for (int s : {-1, 1}) {
    parts.push_back(make_part(Shape::box({0.5 * sx, 0.5 * wall, 0.5 * sz}), {0, s * (0.5 * sy - 0.5 * wall), 0.5 * sz},
                              material));
    parts.push_back(make_part(Shape::box({0.5 * wall, 0.5 * sy - wall, 0.5 * sz}),
                              {s * (0.5 * sx - 0.5 * wall), 0, 0.5 * sz}, material));
  }
}

const char* kObjectTypes = "box, cylinder, sphere, bin, tray, pegboard, shelf, sheet, screwdriver, wrench, hammer";

SceneObject read_object(const Reader& r, std::size_t index) {
  r.expect_object();
  SceneObject object;
  object.type = r.string("type", "");
  if (object.type.empty()) r.fail("type", std::string("is required (one of: ") + kObjectTypes + ")");
  object.name = r.string("name", object.type + "-" + std::to_string(index));
  const std::string attached = r.string("attached", "bench");
  if (attached == "bench") {
    object.attached = Attachment::kBench;
  } else if (attached == "room") {
    object.attached = Attachment::kRoom;
  } else {
    r.fail("attached", "must be \"bench\" or \"room\"");
  }
  const Eigen::Vector3d position = r.vector<3>("position", Eigen::Vector3d::Zero(), -20.0, 20.0, "[m]", true);
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (r.has("rpy_deg") && r.has("yaw_deg")) r.fail("yaw_deg", "cannot be given together with rpy_deg");
  rpy = r.vector<3>("rpy_deg", rpy, -360.0, 360.0, "[deg]");
  rpy.z() = r.number("yaw_deg", rpy.z(), -360.0, 360.0, "[deg]");
  object.T_parent_object = make_pose_rpy(deg_to_rad(rpy.x()), deg_to_rad(rpy.y()), deg_to_rad(rpy.z()), position);

  const std::string& type = object.type;
  std::vector<Part>& parts = object.parts;
  auto size3 = [&](const Eigen::Vector3d& fallback) {
    return r.vector<3>("size", fallback, 1e-3, 10.0, "[m]", fallback.isZero());
  };
  if (type == "box") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "size", "material"});
    const Eigen::Vector3d size = size3(Eigen::Vector3d::Zero());
    parts.push_back(make_part(Shape::box(0.5 * size), {0, 0, 0.5 * size.z()}, read_material(r, "material", "cardboard")));
  } else if (type == "cylinder") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "radius", "height", "lying",
                  "material"});
    const double radius = r.required_number("radius", 1e-3, 5.0, "[m]");
    const double h = r.required_number("height", 1e-3, 10.0, "[m]");
    const Material m = read_material(r, "material", "plastic-grey");
    if (r.boolean("lying", false)) {
      parts.push_back(make_part(Shape::cylinder(radius, 0.5 * h), {0, 0, radius}, m, rotation_y(kPi / 2)));
    } else {
      parts.push_back(make_part(Shape::cylinder(radius, 0.5 * h), {0, 0, 0.5 * h}, m));
    }
  } else if (type == "sphere") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "radius", "material"});
    const double radius = r.required_number("radius", 1e-3, 5.0, "[m]");
    parts.push_back(make_part(Shape::sphere(radius), {0, 0, radius}, read_material(r, "material", "plastic-bright")));
  } else if (type == "bin" || type == "tray") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "size", "wall", "material"});
    const Eigen::Vector3d size =
        size3(type == "tray" ? Eigen::Vector3d(0.35, 0.25, 0.04) : Eigen::Vector3d(0.15, 0.24, 0.12));
    const double wall = r.number("wall", 0.004, 5e-4, 0.2 * std::min(size.x(), size.y()), "[m]");
    add_container(parts, size, wall, read_material(r, "material", type == "tray" ? "plastic-grey" : "bin"));
  } else if (type == "pegboard") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "width", "height", "thickness",
                  "material"});
    const double w = r.number("width", 1.2, 0.05, 10.0, "[m]");
    const double h = r.number("height", 0.6, 0.05, 5.0, "[m]");
    const double t = r.number("thickness", 0.02, 1e-3, 0.2, "[m]");
    parts.push_back(make_part(Shape::box({0.5 * w, 0.5 * t, 0.5 * h}), {0, 0, 0.5 * h}, read_material(r, "material", "pegboard")));
  } else if (type == "shelf") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "size", "boards", "thickness",
                  "material"});
    const Eigen::Vector3d size = size3(Eigen::Vector3d(0.4, 0.25, 0.5));
    const int boards = static_cast<int>(r.number("boards", 3, 2, 10));
    const double t = r.number("thickness", 0.018, 1e-3, 0.1, "[m]");
    const Material m = read_material(r, "material", "wood-dark");
    for (int s : {-1, 1}) {
      parts.push_back(make_part(Shape::box({0.5 * t, 0.5 * size.y(), 0.5 * size.z()}),
                                {s * (0.5 * size.x() - 0.5 * t), 0, 0.5 * size.z()}, m));
    }
    for (int k = 0; k < boards; ++k) {
      const double z = 0.5 * t + k * (size.z() - t) / (boards - 1);
      parts.push_back(make_part(Shape::box({0.5 * size.x() - t, 0.5 * size.y(), 0.5 * t}), {0, 0, z}, m));
    }
  } else if (type == "sheet") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "size", "material"});
    const Eigen::Vector2d size = r.vector<2>("size", Eigen::Vector2d(0.21, 0.297), 1e-3, 10.0, "[m]");
    parts.push_back(make_part(Shape::box({0.5 * size.x(), 0.5 * size.y(), 0.0005}), {0, 0, 0.0005},
                              read_material(r, "material", "printed")));
  } else if (type == "screwdriver") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "length", "material"});
    const double l = r.number("length", 0.2, 0.05, 1.0, "[m]");
    Material shaft;
    material_preset("metal", shaft);
    const double handle_r = 0.07 * l;
    parts.push_back(make_part(Shape::cylinder(handle_r, 0.2 * l), {-0.3 * l, 0, handle_r},
                              read_material(r, "material", "plastic-dark"), rotation_y(kPi / 2)));
    parts.push_back(make_part(Shape::cylinder(0.018 * l, 0.3 * l), {0.2 * l, 0, handle_r}, shaft, rotation_y(kPi / 2)));
  } else if (type == "wrench") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "length", "material"});
    const double l = r.number("length", 0.2, 0.05, 1.0, "[m]");
    const Material m = read_material(r, "material", "metal");
    const double t = 0.03 * l;
    parts.push_back(make_part(Shape::box({0.4 * l, 0.06 * l, 0.5 * t}), {0, 0, 0.5 * t}, m));
    for (int s : {-1, 1}) parts.push_back(make_part(Shape::cylinder(0.1 * l, 0.5 * t), {s * 0.42 * l, 0, 0.5 * t}, m));
  } else if (type == "hammer") {
    r.allow_only({"type", "name", "attached", "position", "rpy_deg", "yaw_deg", "length", "material"});
    const double l = r.number("length", 0.3, 0.1, 1.0, "[m]");
    Material head;
    material_preset("metal", head);
    const double handle = 0.045 * l;
    parts.push_back(make_part(Shape::box({0.5 * l, 0.5 * handle, 0.5 * handle}), {0, 0, 0.5 * handle},
                              read_material(r, "material", "wood")));
    parts.push_back(make_part(Shape::box({0.07 * l, 0.2 * l, 0.07 * l}), {0.45 * l, 0, 0.07 * l}, head));
  } else {
    r.fail("type", "'" + type + "' is not an object type (known: " + kObjectTypes + ")");
  }
  return object;
}

Person read_person(const Reader& r, std::size_t index) {
  r.expect_object();
  r.allow_only({"name", "position", "facing_deg", "height", "clothing", "skin", "hair"});
  Person p;
  p.name = r.string("name", "person-" + std::to_string(index));
  p.position_m = r.vector<2>("position", Eigen::Vector2d::Zero(), -20.0, 20.0, "[m]", true);
  p.facing_rad = deg_to_rad(r.number("facing_deg", 90.0, -360.0, 360.0, "[deg]"));
  p.height_m = r.number("height", 1.75, 1.0, 2.2, "[m]");
  p.clothing = read_material(r, "clothing", "fabric");
  p.skin = read_material(r, "skin", "skin");
  p.hair = read_material(r, "hair", "hair");
  return p;
}

Wall read_wall(const Reader& r) {
  r.expect_object();
  r.allow_only({"center", "facing_deg", "width", "height", "material"});
  Wall w;
  w.centre_m = r.vector<3>("center", Eigen::Vector3d::Zero(), -50.0, 50.0, "[m]", true);
  w.facing_rad = deg_to_rad(r.number("facing_deg", -90.0, -360.0, 360.0, "[deg]"));
  w.width_m = r.number("width", 4.0, 0.01, 100.0, "[m]");
  w.height_m = r.number("height", 2.5, 0.01, 100.0, "[m]");
  w.material = read_material(r, "material", "wall");
  return w;
}

// Gives every surface whose description did not fix a seed its own one, so equal presets do not repeat.
void seed_materials(std::vector<Part>& parts, std::uint64_t key) {
  for (std::size_t k = 0; k < parts.size(); ++k) {
    parts[k].material.seed = static_cast<std::uint32_t>(hash_keys(key, k) & 0xffffffffULL);
  }
}

}  // namespace

void apply_sensor_overrides(const nlohmann::json& sensor, const std::string& context, SensorModel& m) {
  const Reader r(sensor, "sensor", context);
  r.expect_object();
  struct NumberField {
    const char* name;
    double* value;
    double lo, hi;
  };
  struct BoolField {
    const char* name;
    bool* value;
  };
  const NumberField numbers[] = {
      {"min_depth_m", &m.min_depth_m, 0.0, 20.0},
      {"max_depth_m", &m.max_depth_m, 0.0, 60.0},
      {"noise_scale", &m.noise_scale, 0.0, 100.0},
      {"lateral_noise_px", &m.lateral_noise_px, 0.0, 5.0},
      {"noise_reference_amplitude", &m.noise_reference_amplitude, 0.0, 65535.0},
      {"depth_step_m", &m.depth_step_m, 1e-5, 0.1},
      {"ir_gain", &m.ir_gain, 1e-3, 1e9},
      {"ir_falloff_exponent", &m.ir_falloff_exponent, 0.0, 10.0},
      {"ir_shot_noise_gain", &m.ir_shot_noise_gain, 0.0, 1000.0},
      {"ir_read_noise", &m.ir_read_noise, 0.0, 1000.0},
      {"ir_saturation", &m.ir_saturation, 1.0, 65535.0},
      {"min_amplitude", &m.min_amplitude, 0.0, 65535.0},
      {"edge_depth_jump_m", &m.edge_depth_jump_m, 1e-4, 10.0},
      {"edge_filter_removal", &m.edge_filter_removal, 0.0, 1.0},
      {"multipath_strength", &m.multipath_strength, 0.0, 10.0},
      {"multipath_length_m", &m.multipath_length_m, 1e-3, 10.0},
  };
  const BoolField flags[] = {{"axial_noise", &m.axial_noise},
                             {"ir_noise", &m.ir_noise},
                             {"flying_pixels", &m.flying_pixels},
                             {"multipath", &m.multipath}};
  for (auto it = sensor.begin(); it != sensor.end(); ++it) {
    bool known = it.key() == "invalid_depth";
    for (const NumberField& f : numbers) known = known || it.key() == f.name;
    for (const BoolField& f : flags) known = known || it.key() == f.name;
    if (!known) {
      std::vector<std::string> names{"invalid_depth"};
      for (const NumberField& f : numbers) names.emplace_back(f.name);
      for (const BoolField& f : flags) names.emplace_back(f.name);
      r.fail(it.key(), "is not a sensor setting (known: " + join(names) + ")");
    }
  }
  for (const NumberField& f : numbers) *f.value = r.number(f.name, *f.value, f.lo, f.hi);
  for (const BoolField& f : flags) *f.value = r.boolean(f.name, *f.value);
  m.invalid_depth = static_cast<std::uint16_t>(r.number("invalid_depth", m.invalid_depth, 0, 65535));
  m.validate(context);
}

Scene scene_from_json(const nlohmann::json& json, const std::string& context_in) {
  const std::string context = context_in.empty() ? "scene" : context_in;
  const Reader root(json, "", context);
  root.expect_object();
  root.allow_only({"format", "name", "bench", "room", "camera", "objects", "people", "sensor"});
  const std::string format = root.string("format", "recal-scene/1");
  if (format != "recal-scene/1") root.fail("format", "must be \"recal-scene/1\" (got \"" + format + "\")");

  Scene scene;
  scene.name = root.string("name", "custom");

  Bench& bench = scene.bench;
  material_preset("wood", bench.top);
  material_preset("metal", bench.frame);
  if (root.has("bench")) {
    const Reader b = root.child("bench");
    b.expect_object();
    b.allow_only({"length", "depth", "height", "top_thickness", "leg_width", "legs", "top_material", "frame_material"});
    bench.length_m = b.number("length", bench.length_m, 0.2, 10.0, "[m]");
    bench.depth_m = b.number("depth", bench.depth_m, 0.2, 5.0, "[m]");
    bench.height_m = b.number("height", bench.height_m, 0.1, 3.0, "[m]");
    bench.top_thickness_m = b.number("top_thickness", bench.top_thickness_m, 0.005, 0.5 * bench.height_m, "[m]");
    bench.leg_width_m = b.number("leg_width", bench.leg_width_m, 0.01, 0.3, "[m]");
    bench.legs = b.boolean("legs", bench.legs);
    bench.top = read_material(b, "top_material", "wood");
    bench.frame = read_material(b, "frame_material", "metal");
  }
  bench.top.seed = static_cast<std::uint32_t>(hash_keys(0xbe7c4ULL, 1));
  bench.frame.seed = static_cast<std::uint32_t>(hash_keys(0xbe7c4ULL, 2));

  Room& room = scene.room;
  material_preset("concrete", room.floor_material);
  if (root.has("room")) {
    const Reader r = root.child("room");
    r.expect_object();
    r.allow_only({"floor", "floor_material", "floor_size", "walls"});
    room.floor = r.boolean("floor", true);
    room.floor_material = read_material(r, "floor_material", "concrete");
    room.floor_half_size_m = 0.5 * r.number("floor_size", 2 * room.floor_half_size_m, 0.5, 200.0, "[m]");
    if (r.has("walls")) {
      const Reader walls = r.child("walls");
      if (!walls.value().is_array()) walls.fail("", "must be an array of walls");
      for (std::size_t i = 0; i < walls.value().size(); ++i) {
        Wall w = read_wall(Reader(walls.value()[i], walls.path() + "[" + std::to_string(i) + "]", context));
        w.material.seed = static_cast<std::uint32_t>(hash_keys(0x3a115ULL, i));
        room.walls.push_back(w);
      }
    }
  }
  room.floor_material.seed = static_cast<std::uint32_t>(hash_keys(0xf100bULL, 0));

  scene.T_world_camera = look_at(Eigen::Vector3d(0.0, -0.2, 1.4), Eigen::Vector3d(0.0, 0.1, 0.0));
  if (root.has("camera")) {
    const Reader c = root.child("camera");
    c.expect_object();
    c.allow_only({"position", "look_at", "T_world_camera"});
    if (c.has("T_world_camera")) {
      if (c.has("position") || c.has("look_at")) c.fail("T_world_camera", "cannot be given with position/look_at");
      const nlohmann::json& m = c.value().at("T_world_camera");
      Eigen::Matrix4d M;
      const char* expected = "must be a 4x4 array of numbers (row-major rigid transform)";
      if (!m.is_array() || m.size() != 4) c.fail("T_world_camera", expected);
      for (std::size_t row = 0; row < 4; ++row) {
        if (!m[row].is_array() || m[row].size() != 4) c.fail("T_world_camera", expected);
        for (std::size_t col = 0; col < 4; ++col) {
          if (!m[row][col].is_number()) c.fail("T_world_camera", expected);
          M(static_cast<int>(row), static_cast<int>(col)) = m[row][col].get<double>();
        }
      }
      scene.T_world_camera = to_pose_checked(M, context + ": " + c.field("T_world_camera"));
    } else {
      const Eigen::Vector3d eye = c.vector<3>("position", Eigen::Vector3d(0.0, -0.2, 1.4), -20.0, 20.0, "[m]", true);
      const Eigen::Vector3d target = c.vector<3>("look_at", Eigen::Vector3d(0.0, 0.1, 0.0), -20.0, 20.0, "[m]");
      if ((target - eye).norm() < 1e-3) c.fail("look_at", "must differ from camera.position");
      scene.T_world_camera = look_at(eye, target);
    }
  }

  if (root.has("objects")) {
    const Reader objects = root.child("objects");
    if (!objects.value().is_array()) objects.fail("", "must be an array of objects");
    for (std::size_t i = 0; i < objects.value().size(); ++i) {
      const Reader o(objects.value()[i], objects.path() + "[" + std::to_string(i) + "]", context);
      SceneObject object = read_object(o, i);
      bool explicit_seed = false;
      if (o.has("material")) read_material(o, "material", "plain", explicit_seed);
      if (!explicit_seed) seed_materials(object.parts, hash_keys(0x0b1ec7ULL, i));
      for (const SceneObject& other : scene.objects) {
        if (other.name == object.name) o.fail("name", "'" + object.name + "' is used by another object");
      }
      scene.objects.push_back(std::move(object));
    }
  }
  if (root.has("people")) {
    const Reader people = root.child("people");
    if (!people.value().is_array()) people.fail("", "must be an array of people");
    for (std::size_t i = 0; i < people.value().size(); ++i) {
      Person p = read_person(Reader(people.value()[i], people.path() + "[" + std::to_string(i) + "]", context), i);
      p.clothing.seed = static_cast<std::uint32_t>(hash_keys(0xc107eULL, i));
      scene.people.push_back(p);
    }
  }
  if (root.has("sensor")) apply_sensor_overrides(json.at("sensor"), context, scene.sensor);
  return scene;
}

Scene read_scene(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string(), "cannot open scene file");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e400), which is valid JSON syntax.
    throw Error(file.string(), std::string("is not valid JSON: ") + e.what());
  }
  return scene_from_json(json, file.string());
}

}  // namespace recal::sim
