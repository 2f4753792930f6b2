#include "recal/sim/procedural_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/random.hpp"
#include "recal/sim/scene_json.hpp"

namespace recal::sim {
namespace {

using nlohmann::json;

// Range [m] from the camera to the point of the bench top it looks at: close enough for the sensor's noise to stay
// a few millimetres, far enough to see the bench, and well inside the Kinect v2's 0.5-4.5 m.
constexpr double kMinViewRange = 0.7, kMaxViewRange = 2.5;
// No object surface comes closer to the camera than this [m] (the sensor sees nothing below 0.5 m).
constexpr double kEyeClearance = 0.6;
// Room between placed things on the bench and to its edges [m].
constexpr double kGap = 0.01;
// The JSON schema's limits on the bench top [m].
constexpr double kMaxBenchLength = 10.0, kMaxBenchDepth = 5.0;

const char* const kFamilyNames[] = {"work-cell", "flat-table", "floor-only", "extrusion"};

std::string fixed(double x, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, x);
  return text;
}

// The cell's random draws from one counter-based stream per purpose. Each draw is its own statement (or an element
// of a braced list, which C++ evaluates in order), never two arguments of one call, whose order is unspecified.
class Draw {
 public:
  explicit Draw(std::uint64_t key) : random_(key) {}
  double uniform(double lo, double hi) { return random_.uniform(lo, hi); }
  double angle_deg(double lo_deg, double hi_deg) { return deg_to_rad(random_.uniform(lo_deg, hi_deg)); }
  bool chance(double p) { return random_.uniform() < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(random_.below(static_cast<std::uint64_t>(hi - lo + 1))); }
  std::string pick(std::initializer_list<const char*> options) {
    return *(options.begin() + random_.below(options.size()));
  }
  /// A material preset with its own texture layout.
  json material(const std::string& preset, json overrides = json::object()) {
    overrides["preset"] = preset;
    overrides["seed"] = static_cast<std::uint32_t>(random_.next_u64() & 0xffffffffULL);
    return overrides;
  }

 private:
  RandomStream random_;
};

// A surface of uniform IR albedo: no texture for keypoints (the degenerate cells).
json plain(double albedo) { return {{"preset", "plastic-grey"}, {"pattern", "plain"}, {"albedo", albedo}}; }

// The camera looking at `target` from `range_m` away, its optical axis `tilt` below horizontal, its view direction
// turned by `azimuth` from +y (towards the back of the bench) about z, and rolled about the optical axis.
Eigen::Isometry3d aim_camera(const Eigen::Vector3d& target, double range_m, double tilt, double azimuth, double roll) {
  const Eigen::Vector3d view(std::sin(azimuth) * std::cos(tilt), std::cos(azimuth) * std::cos(tilt), -std::sin(tilt));
  Eigen::Isometry3d T = look_at(target - range_m * view, target);
  T.linear() = T.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

double tilt_of(const Eigen::Isometry3d& T_world_camera) {
  return std::asin(std::clamp(-T_world_camera.linear()(2, 2), -1.0, 1.0));
}

// Rays of the Kinect v2 through a grid of its pixels and its border, in the world frame.
std::vector<Eigen::Vector3d> view_rays(const Eigen::Isometry3d& T_world_camera) {
  static const std::vector<Eigen::Vector3d> rays_camera = [] {
    const Intrinsics k = Intrinsics::kinect_v2();
    std::vector<Eigen::Vector3d> rays;
    for (int v = 0; v <= k.height; v += 8) {
      for (int u = 0; u <= k.width; u += 8) {
        const bool border = v == 0 || u == 0 || v + 8 > k.height || u + 8 > k.width;
        if (!border && (u % 32 != 0 || v % 32 != 0)) continue;
        rays.push_back(k.unproject(Eigen::Vector2d(std::min(u, k.width - 1), std::min(v, k.height - 1))));
      }
    }
    return rays;
  }();
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& r : rays_camera) out.push_back(T_world_camera.linear() * r);
  return out;
}

// Where the camera's view meets the plane z = 0 with a depth (camera z) up to `max_depth_m`: the world xy box of
// those points. With `every_ray`, a ray that misses the plane within that depth makes the view unusable (nullopt).
std::optional<Eigen::AlignedBox2d> view_footprint(const Eigen::Isometry3d& T_world_camera, double max_depth_m,
                                                  bool every_ray) {
  Eigen::AlignedBox2d box;
  const Eigen::Vector3d eye = T_world_camera.translation();
  for (const Eigen::Vector3d& ray : view_rays(T_world_camera)) {
    // The ray has camera depth 1 per unit of its parameter: p = eye + z ray.
    const double z = ray.z() < 0.0 ? -eye.z() / ray.z() : std::numeric_limits<double>::infinity();
    if (z > max_depth_m) {
      if (every_ray) return std::nullopt;
      continue;
    }
    box.extend(Eigen::Vector2d(eye.head<2>() + z * ray.head<2>()));
  }
  return box;
}

// The largest |x| [m] of anything the camera can see within `max_depth_m`.
double view_reach_x(const Eigen::Isometry3d& T_world_camera, double max_depth_m) {
  const Eigen::Vector3d eye = T_world_camera.translation();
  double reach = std::abs(eye.x());
  for (const Eigen::Vector3d& ray : view_rays(T_world_camera)) {
    reach = std::max(reach, std::abs(eye.x() + max_depth_m * ray.x()));
  }
  return reach;
}

// One object of a scene description as the scene parser builds it (its parts give its extent).
SceneObject parse_object(const json& object) {
  const json scene = {{"format", "recal-scene/1"}, {"objects", json::array({object})}};
  return scene_from_json(scene, "procedural cell").objects.front();
}

// The parts' bounds in the object's base frame: radius about the origin in xy, top above the base [m].
struct ObjectExtent {
  double radius_m = 0.0;
  double top_m = 0.0;
};

ObjectExtent extent_of(const SceneObject& object) {
  ObjectExtent e;
  for (const Part& part : object.parts) {
    const Eigen::Vector3d half = part.T_object_part.linear().cwiseAbs() * part.shape.local_bounds();
    const Eigen::Vector3d& centre = part.T_object_part.translation();
    e.radius_m = std::max(e.radius_m, centre.head<2>().norm() + half.head<2>().norm());
    e.top_m = std::max(e.top_m, centre.z() + half.z());
  }
  return e;
}

// A fixture's footprint on the bench (bench xy box) and its top (bench z) [m].
struct Footprint {
  Eigen::AlignedBox2d xy;
  double top_m = 0.0;
};

Footprint footprint_of(const SceneObject& object) {
  Footprint f;
  for (const Part& part : object.parts) {
    const Eigen::Isometry3d T = object.T_parent_object * part.T_object_part;
    const Eigen::Vector3d half = T.linear().cwiseAbs() * part.shape.local_bounds();
    f.xy.extend(Eigen::Vector2d(T.translation().head<2>() - half.head<2>()));
    f.xy.extend(Eigen::Vector2d(T.translation().head<2>() + half.head<2>()));
    f.top_m = std::max(f.top_m, T.translation().z() + half.z());
  }
  return f;
}

bool is_item(const std::string& name) { return name.rfind("item-", 0) == 0; }

// What is on a bench top, for placing loose objects: fixtures as boxes, objects as discs.
class BenchLayout {
 public:
  BenchLayout(double length_m, double depth_m, const Eigen::Vector3d& eye_world)
      : half_length_(0.5 * length_m), half_depth_(0.5 * depth_m), eye_(eye_world) {}

  /// The layout of a generated cell: its fixtures and its loose objects ("item-*").
  static BenchLayout of(const Scene& scene) {
    BenchLayout layout(scene.bench.length_m, scene.bench.depth_m, scene.T_world_camera.translation());
    for (const SceneObject& object : scene.objects) {
      if (object.attached != Attachment::kBench) continue;
      if (is_item(object.name)) {
        layout.add_item(object.name, object.T_parent_object.translation().head<2>(), extent_of(object));
      } else {
        layout.add_fixture(footprint_of(object));
      }
    }
    return layout;
  }

  /// True when something of this footprint and top height leaves the camera its clearance.
  bool clear_of_eye(double distance_xy_m, double top_m) const {
    return std::hypot(std::max(0.0, distance_xy_m), std::max(0.0, eye_.z() - top_m)) >= kEyeClearance;
  }
  bool clear_of_eye(const Footprint& f) const { return clear_of_eye(f.xy.exteriorDistance(eye_.head<2>()), f.top_m); }

  bool fits(const Eigen::Vector2d& centre, const ObjectExtent& e) const {
    const double r = e.radius_m;
    if (std::abs(centre.x()) + r > half_length_ - kGap || std::abs(centre.y()) + r > half_depth_ - kGap) return false;
    for (const Eigen::AlignedBox2d& box : fixtures_) {
      if (box.exteriorDistance(centre) < r + kGap) return false;
    }
    for (const Item& item : items_) {
      if ((item.centre - centre).norm() < r + item.radius_m + kGap) return false;
    }
    return clear_of_eye((centre - eye_.head<2>()).norm() - r, e.top_m);
  }

  /// A free place for an object of extent `e`: near `around` (within `reach_m`) when given, else anywhere.
  std::optional<Eigen::Vector2d> find_place(const ObjectExtent& e, Draw& draw,
                                            const std::optional<Eigen::Vector2d>& around = std::nullopt,
                                            double reach_m = 0.0) const {
    for (int attempt = 0; attempt < 40; ++attempt) {
      Eigen::Vector2d c;
      if (around) {
        const double angle = draw.uniform(0.0, 2.0 * kPi), distance = draw.uniform(0.3 * reach_m, reach_m);
        c = *around + distance * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      } else {
        c.x() = draw.uniform(-half_length_, half_length_);
        c.y() = draw.uniform(-half_depth_, half_depth_);
      }
      if (fits(c, e)) return c;
    }
    return std::nullopt;
  }

  void add_fixture(const Footprint& f) { fixtures_.push_back(f.xy); }
  void add_item(const std::string& name, const Eigen::Vector2d& centre, const ObjectExtent& e) {
    items_.push_back({name, centre, e.radius_m});
  }
  void remove_item(const std::string& name) {
    items_.erase(std::remove_if(items_.begin(), items_.end(), [&](const Item& i) { return i.name == name; }),
                 items_.end());
  }

 private:
  struct Item {
    std::string name;
    Eigen::Vector2d centre;
    double radius_m;
  };
  double half_length_, half_depth_;
  Eigen::Vector3d eye_;
  std::vector<Eigen::AlignedBox2d> fixtures_;
  std::vector<Item> items_;
};

// A loose object of random type and size: flat (30 %), medium (50 %) or tall (20 %). Position and yaw are set when
// it is placed.
json draw_item(Draw& d, const std::string& name) {
  const double u = d.uniform(0.0, 1.0);
  const double height = u < 0.3 ? d.uniform(0.005, 0.04) : u < 0.8 ? d.uniform(0.04, 0.2) : d.uniform(0.2, 0.5);
  json o = {{"name", name}, {"position", {0.0, 0.0, 0.0}}, {"yaw_deg", 0.0}};
  const double type = d.uniform(0.0, 1.0);
  if (type < 0.35) {
    o["type"] = "box";
    o["size"] = {d.uniform(0.04, 0.35), d.uniform(0.04, 0.35), height};
    o["material"] = d.material(
        d.pick({"cardboard", "cardboard-plain", "plastic-bright", "plastic-grey", "plastic-dark", "printed", "foam"}));
  } else if (type < 0.6) {
    o["type"] = "cylinder";
    if (d.chance(0.3)) {
      o["lying"] = true;
      o["radius"] = d.uniform(0.015, 0.08);
      o["height"] = d.uniform(0.08, 0.4);
    } else {
      o["radius"] = d.uniform(0.02, 0.12);
      o["height"] = std::max(height, 0.02);
    }
    o["material"] = d.material(d.pick({"plastic-grey", "plastic-bright", "metal", "plastic-dark", "printed"}));
  } else if (type < 0.78) {
    o["type"] = "bin";
    o["size"] = {d.uniform(0.1, 0.35), d.uniform(0.1, 0.35), std::clamp(height, 0.05, 0.3)};
    o["wall"] = d.uniform(0.003, 0.008);
    o["material"] = d.material("bin", {{"albedo", d.uniform(0.1, 0.7)}});
  } else if (type < 0.88) {
    o["type"] = "tray";
    o["size"] = {d.uniform(0.2, 0.45), d.uniform(0.15, 0.35), d.uniform(0.02, 0.06)};
    o["material"] = d.material(d.pick({"plastic-grey", "plastic-dark"}));
  } else if (type < 0.94) {
    o["type"] = "sphere";
    o["radius"] = d.uniform(0.02, 0.08);
    o["material"] = d.material(d.pick({"plastic-bright", "rubber-black"}));
  } else {
    o["type"] = "sheet";
    o["size"] = {d.uniform(0.1, 0.3), d.uniform(0.1, 0.4)};
    o["material"] = d.material(d.pick({"printed", "code", "barcode"}));
  }
  return o;
}

// Draws loose objects and puts them where they fit until `count` stand on the bench (or attempts run out).
int place_items(BenchLayout& layout, Draw& d, int count, const std::string& prefix, json& objects) {
  int placed = 0;
  for (int attempt = 0; placed < count && attempt < 4 * count + 8; ++attempt) {
    json item = draw_item(d, prefix + std::to_string(placed));
    const ObjectExtent extent = extent_of(parse_object(item));
    const std::optional<Eigen::Vector2d> at = layout.find_place(extent, d);
    if (!at) continue;
    item["position"] = {at->x(), at->y(), 0.0};
    item["yaw_deg"] = d.uniform(0.0, 180.0);
    layout.add_item(item["name"].get<std::string>(), *at, extent);
    objects.push_back(item);
    ++placed;
  }
  return placed;
}

json wall_json(const Eigen::Vector3d& centre, double facing_deg, double width, double height, const json& material) {
  return {{"center", {centre.x(), centre.y(), centre.z()}},
          {"facing_deg", facing_deg},
          {"width", width},
          {"height", height},
          {"material", material}};
}

json camera_json(const Eigen::Isometry3d& T) { return {{"T_world_camera", pose_json(T)}}; }

json bench_json(double length, double depth, double height, double thickness, bool legs, const json& top,
                const json& frame) {
  return {{"length", length}, {"depth", depth},      {"height", height},       {"top_thickness", thickness},
          {"legs", legs},     {"top_material", top}, {"frame_material", frame}};
}

// Camera height above the floor, tilt and bench height, drawn together so that the range to the point looked at,
// rise / sin(tilt), stays within [kMinViewRange, kMaxViewRange] with the bench 0.3-1.05 m high and the camera at
// least 0.2 m above its top. The height is uniform in 0.6-2.5 m, the tilt uniform in what that height allows of
// 20-90 degrees (a camera at 0.6 m looks across the bench, one at 2.5 m cannot look that flat).
struct CameraDraw {
  double height_m, tilt_rad, bench_height_m;
};

CameraDraw draw_camera(Draw& d) {
  const double height = d.uniform(0.6, 2.5);
  const double rise_lo = std::max(0.2, height - 1.05), rise_hi = height - 0.3;
  const double sin_lo = std::max(std::sin(deg_to_rad(20.0)), rise_lo / kMaxViewRange);
  const double sin_hi = std::min(1.0, rise_hi / kMinViewRange);
  const double tilt = d.uniform(std::asin(sin_lo), std::asin(sin_hi));
  const double s = std::sin(tilt);
  const double rise = d.uniform(std::max(rise_lo, kMinViewRange * s), std::min(rise_hi, kMaxViewRange * s));
  return {height, tilt, height - rise};
}

ProceduralCell start_cell(CellFamily family, std::uint64_t seed) {
  ProceduralCell cell;
  cell.family = family;
  cell.seed = seed;
  cell.degenerate = family != CellFamily::kWorkCell;
  return cell;
}

ProceduralCell finish(ProceduralCell cell, json scene) {
  cell.label = cell.degenerate ? "degenerate:" + to_string(cell.family) : to_string(cell.family);
  cell.scene_json = std::move(scene);
  cell.scene = scene_from_json(cell.scene_json, "procedural cell " + cell.scene_json["name"].get<std::string>());
  cell.camera_tilt_rad = tilt_of(cell.scene.T_world_camera);
  return cell;
}

json scene_header(const std::string& name) { return {{"format", "recal-scene/1"}, {"name", name}}; }

ProceduralCell work_cell(std::uint64_t seed) {
  ProceduralCell cell = start_cell(CellFamily::kWorkCell, seed);
  Draw cam(hash_keys(seed, 0xce11ULL, 1)), room(hash_keys(seed, 0xce11ULL, 2)), items(hash_keys(seed, 0xce11ULL, 3)),
      people(hash_keys(seed, 0xce11ULL, 4));

  const CameraDraw c = draw_camera(cam);
  const double length = room.uniform(1.0, 2.4), depth = room.uniform(0.6, 1.0);
  const double target_x = cam.uniform(-0.2, 0.2) * length, target_y = cam.uniform(-0.15, 0.15) * depth;
  const double azimuth = cam.angle_deg(-40.0, 40.0), roll = cam.angle_deg(-4.0, 4.0);
  const double rise = c.height_m - c.bench_height_m;
  const Eigen::Isometry3d T_world_camera =
      aim_camera(Eigen::Vector3d(target_x, target_y, 0.0), rise / std::sin(c.tilt_rad), c.tilt_rad, azimuth, roll);
  const Eigen::Vector3d eye = T_world_camera.translation();
  cell.camera_height_m = c.height_m;
  cell.bench_height_m = c.bench_height_m;

  json scene = scene_header("work-cell-" + std::to_string(seed));
  const double thickness = room.uniform(0.025, 0.05);
  const bool legs = room.chance(0.9);
  const json top = room.material(room.pick({"wood", "laminate", "wood-dark", "cutting-mat", "metal"}));
  const json frame = room.material(room.pick({"metal", "wood-dark", "plastic-dark"}));
  scene["bench"] = bench_json(length, depth, c.bench_height_m, thickness, legs, top, frame);
  scene["camera"] = camera_json(T_world_camera);
  json objects = json::array();
  BenchLayout layout(length, depth, eye);
  // Fixtures at the back of the bench, kept where they leave the camera its clearance.
  auto add_fixture = [&](json fixture) {
    const Footprint f = footprint_of(parse_object(fixture));
    if (!layout.clear_of_eye(f)) return false;
    layout.add_fixture(f);
    objects.push_back(std::move(fixture));
    return true;
  };
  if (room.chance(0.25)) {
    const double width = room.uniform(0.5, length - 0.1);
    cell.pegboard = add_fixture({{"type", "pegboard"},
                                 {"name", "pegboard"},
                                 {"position", {room.uniform(-0.5, 0.5) * (length - width), 0.5 * depth - 0.02, 0.0}},
                                 {"width", width},
                                 {"height", room.uniform(0.35, 0.8)},
                                 {"material", room.material("pegboard")}});
  }
  if (room.chance(0.4)) {
    const double sx = room.uniform(0.3, std::min(0.8, 0.45 * length));
    const double sy = room.uniform(0.18, std::min(0.32, 0.4 * depth));
    const double back = 0.5 * depth - kGap - (cell.pegboard ? 0.03 : 0.0), room_x = 0.5 * (length - sx) - 0.02;
    cell.shelf = add_fixture({{"type", "shelf"},
                              {"name", "shelf"},
                              {"position", {room.uniform(-1.0, 1.0) * room_x, back - 0.5 * sy, 0.0}},
                              {"size", {sx, sy, room.uniform(0.3, 0.8)}},
                              {"boards", room.integer(2, 4)},
                              {"material", room.material(room.pick({"wood-dark", "wood", "metal"}))}});
  }
  cell.objects = place_items(layout, items, items.integer(0, 15), "item-", objects);

  // The room: a floor, walls and a cabinet or not, none of them where the camera is.
  json walls = json::array();
  const double floor_z = -c.bench_height_m;
  if (room.chance(0.5)) {
    const double height = room.uniform(2.4, 3.2);
    const double x = room.uniform(-0.5, 0.5), y = 0.5 * depth + room.uniform(0.005, 0.8);
    const double width = room.uniform(4.0, 8.0);
    walls.push_back(wall_json({x, y, floor_z + 0.5 * height}, -90.0, width, height,
                              room.material(room.pick({"wall", "concrete"}))));
    cell.back_wall = true;
  }
  const double side = room.chance(0.5) ? 1.0 : -1.0;
  if (room.chance(0.25)) {
    const double x = side * (0.5 * length + room.uniform(0.2, 1.2)), height = room.uniform(2.4, 3.2);
    const double y = room.uniform(-0.5, 0.5), width = room.uniform(3.0, 6.0);
    if (side * eye.x() < side * x - 0.4) {
      walls.push_back(
          wall_json({x, y, floor_z + 0.5 * height}, side > 0 ? 180.0 : 0.0, width, height, room.material("wall")));
    }
  }
  if (room.chance(0.3)) {
    // On the side away from a side wall.
    Eigen::Vector3d size;
    size.x() = room.uniform(0.4, 0.8);
    size.y() = room.uniform(0.4, 0.7);
    size.z() = room.uniform(0.8, 1.8);
    const double x = -side * (0.5 * length + room.uniform(0.15, 0.6) + 0.5 * size.x());
    const Eigen::Vector2d at(x, room.uniform(-0.3, 0.5) * depth);
    const bool clear = (eye.head<2>() - at).cwiseAbs().maxCoeff() > 0.5 * size.head<2>().maxCoeff() + 0.4 ||
                       eye.z() > floor_z + size.z() + kEyeClearance;
    if (clear) {
      objects.push_back({{"type", "box"},
                         {"name", "cabinet"},
                         {"attached", "room"},
                         {"position", {at.x(), at.y(), floor_z}},
                         {"yaw_deg", room.uniform(-10.0, 10.0)},
                         {"size", {size.x(), size.y(), size.z()}},
                         {"material", room.material(room.pick({"plastic-grey", "metal", "wood-dark"}))}});
    }
  }
  scene["room"] = {{"floor", true},
                   {"floor_material", room.material(room.pick({"concrete", "floor-tiles"}))},
                   {"floor_size", 12.0},
                   {"walls", walls}};
  scene["objects"] = objects;

  // People at the front of the bench, not where the camera hangs.
  json persons = json::array();
  if (people.chance(0.35)) {
    const int count = people.integer(1, 2);
    for (int k = 0; k < count; ++k) {
      const double x = people.uniform(-0.35, 0.35) * length;
      const Eigen::Vector2d at(x, -0.5 * depth - people.uniform(0.3, 0.45));
      const double height = people.uniform(1.55, 1.95);
      const bool clear = (eye.head<2>() - at).norm() > 0.5 || eye.z() + c.bench_height_m > height + 0.3;
      bool apart = true;
      for (const json& p : persons) {
        apart = apart && (Eigen::Vector2d(p["position"][0], p["position"][1]) - at).norm() > 0.55;
      }
      if (!clear || !apart) continue;
      persons.push_back({{"name", "person-" + std::to_string(k)},
                         {"position", {at.x(), at.y()}},
                         {"facing_deg", 90.0 + people.uniform(-15.0, 15.0)},
                         {"height", height},
                         {"clothing", people.pick({"fabric", "fabric-dark"})}});
    }
  }
  scene["people"] = persons;
  cell.people = static_cast<int>(persons.size());

  cell.description = "work cell: bench " + fixed(length, 2) + " x " + fixed(depth, 2) + " m, " +
                     fixed(c.bench_height_m, 2) + " m high, " + std::to_string(cell.objects) + " objects" +
                     (cell.shelf ? ", shelf" : "") + (cell.pegboard ? ", pegboard" : "") +
                     (cell.back_wall ? ", back wall" : "") + ", " + std::to_string(cell.people) +
                     (cell.people == 1 ? " person" : " people") + "; camera " + fixed(c.height_m, 2) +
                     " m above the floor, tilted " + fixed(rad_to_deg(c.tilt_rad), 0) + " deg";
  return finish(std::move(cell), std::move(scene));
}

// Draws views until `accept` takes one (it returns false to ask for another); the draws are few in practice.
template <class Accept>
void draw_view(Accept accept) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    if (accept()) return;
  }
  throw Error("procedural cell: no view satisfied the family's constraints in 100 draws", ErrorKind::kRuntime);
}

// A camera `rise` above a plane (world z = 0) and the plane's extent that holds everything it sees of it within
// `max_depth_m` (with `every_ray`: every pixel must see the plane that close) plus `margin_m` on each side; the
// camera is placed so that this extent is centred on the world origin.
struct PlaneView {
  Eigen::Isometry3d T_world_camera;
  Eigen::Vector2d size_m;
  double rise_m;
};

struct PlaneViewRanges {
  double rise_lo_m, rise_hi_m, tilt_lo_deg, tilt_hi_deg, azimuth_deg, max_depth_m, margin_m;
  bool every_ray;
};

PlaneView draw_plane_view(Draw& d, const PlaneViewRanges& ranges) {
  PlaneView view;
  Eigen::AlignedBox2d footprint;
  draw_view([&] {
    view.rise_m = d.uniform(ranges.rise_lo_m, ranges.rise_hi_m);
    const double tilt = d.angle_deg(ranges.tilt_lo_deg, ranges.tilt_hi_deg);
    const double azimuth = d.angle_deg(-ranges.azimuth_deg, ranges.azimuth_deg), roll = d.angle_deg(-5.0, 5.0);
    view.T_world_camera = aim_camera(Eigen::Vector3d::Zero(), view.rise_m / std::sin(tilt), tilt, azimuth, roll);
    const std::optional<Eigen::AlignedBox2d> f =
        view_footprint(view.T_world_camera, ranges.max_depth_m, ranges.every_ray);
    if (!f || f->isEmpty()) return false;
    footprint = *f;
    view.size_m = footprint.sizes() + Eigen::Vector2d::Constant(2.0 * ranges.margin_m);
    return view.size_m.x() <= kMaxBenchLength && view.size_m.y() <= kMaxBenchDepth;
  });
  view.T_world_camera.translation().head<2>() -= footprint.center();
  return view;
}

const char* const kPlaneFreedom = "free: translation in the plane, rotation about its normal";

void free_in_plane(ProceduralCell& cell) {
  cell.free_translations_world = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  cell.free_rotations_world = {Eigen::Vector3d::UnitZ()};
}

ProceduralCell flat_table(std::uint64_t seed) {
  ProceduralCell cell = start_cell(CellFamily::kFlatTable, seed);
  Draw d(hash_keys(seed, 0xf1a7ULL));
  const PlaneView view = draw_plane_view(d, {0.7, 1.3, 55.0, 90.0, 30.0, 4.0, 0.2, true});
  cell.bench_height_m = d.uniform(0.7, 1.0);
  cell.camera_height_m = cell.bench_height_m + view.rise_m;
  const double albedo = d.uniform(0.3, 0.8);
  json scene = scene_header("flat-table-" + std::to_string(seed));
  scene["bench"] =
      bench_json(view.size_m.x(), view.size_m.y(), cell.bench_height_m, 0.04, true, plain(albedo), plain(0.4));
  scene["room"] = {{"floor", true}, {"floor_material", plain(0.3)}, {"floor_size", 12.0}};
  scene["camera"] = camera_json(view.T_world_camera);
  free_in_plane(cell);
  cell.description = "degenerate (flat table): a bare " + fixed(view.size_m.x(), 2) + " x " +
                     fixed(view.size_m.y(), 2) + " m table top fills the view from " + fixed(view.rise_m, 2) +
                     " m above it, tilted " + fixed(rad_to_deg(tilt_of(view.T_world_camera)), 0) + " deg; " +
                     kPlaneFreedom;
  return finish(std::move(cell), std::move(scene));
}

ProceduralCell floor_only(std::uint64_t seed) {
  ProceduralCell cell = start_cell(CellFamily::kFloorOnly, seed);
  Draw d(hash_keys(seed, 0xf100cULL));
  const PlaneView view = draw_plane_view(d, {0.6, 2.5, 45.0, 90.0, 20.0, SensorModel{}.max_depth_m, 0.5, false});
  cell.camera_height_m = view.rise_m;
  const double albedo = d.uniform(0.2, 0.7);
  json scene = scene_header("floor-only-" + std::to_string(seed));
  // The floor is the bench top at floor level (no legs, no room floor), so that the workspace box covers it.
  scene["bench"] = bench_json(view.size_m.x(), view.size_m.y(), 0.1, 0.05, false, plain(albedo), plain(0.4));
  scene["room"] = {{"floor", false}};
  scene["camera"] = camera_json(view.T_world_camera);
  free_in_plane(cell);
  cell.description = "degenerate (floor only): nothing but a floor in range, camera " + fixed(view.rise_m, 2) +
                     " m above it, tilted " + fixed(rad_to_deg(tilt_of(view.T_world_camera)), 0) + " deg; " +
                     kPlaneFreedom;
  return finish(std::move(cell), std::move(scene));
}

// A profile 10 m long along x, centred at y0 on the bench top: bars (boxes) and pipes (lying cylinders), narrowed
// to fit the top if need be. `kind` names it.
json extrusion_profile(Draw& d, double y0, double depth, std::string& kind) {
  struct Piece {
    double y, z, width, height;  // across the profile, centre [m]; a pipe's width is its diameter
    bool pipe;
  };
  std::vector<Piece> pieces;
  kind = d.pick({"channel", "rail", "steps", "pipes"});
  if (kind == "channel") {
    const double width = d.uniform(0.2, 0.5), base = d.uniform(0.01, 0.03);
    const double wall = d.uniform(0.01, 0.03), wall_height = d.uniform(0.05, 0.2);
    pieces.push_back({0.0, 0.0, width, base, false});
    for (double s : {-1.0, 1.0}) pieces.push_back({s * 0.5 * (width - wall), base, wall, wall_height, false});
  } else if (kind == "rail") {
    const double foot = d.uniform(0.12, 0.3), web = d.uniform(0.01, 0.03), web_height = d.uniform(0.08, 0.2);
    const double head = d.uniform(0.06, 0.2);
    pieces.push_back({0.0, 0.0, foot, 0.015, false});
    pieces.push_back({0.0, 0.015, web, web_height, false});
    pieces.push_back({0.0, 0.015 + web_height, head, 0.015, false});
  } else {
    // Side by side: bars of different heights (steps), or pipes with gaps.
    const bool pipes = kind == "pipes";
    const int count = pipes ? d.integer(1, 3) : d.integer(2, 4);
    double y = 0.0;
    for (int k = 0; k < count; ++k) {
      const double width = pipes ? 2.0 * d.uniform(0.03, 0.12) : d.uniform(0.05, 0.2);
      const double height = pipes ? width : d.uniform(0.02, 0.25);
      pieces.push_back({y + 0.5 * width, 0.0, width, height, pipes});
      y += width + (pipes ? 0.05 : 0.0);
    }
    for (Piece& p : pieces) p.y -= 0.5 * (y - (pipes ? 0.05 : 0.0));
  }
  double lo = 0.0, hi = 0.0;
  for (const Piece& p : pieces) {
    lo = std::min(lo, p.y - 0.5 * p.width);
    hi = std::max(hi, p.y + 0.5 * p.width);
  }
  const double room = depth - 0.04 - 2.0 * std::abs(y0);
  const double narrow = std::min(1.0, room / (hi - lo));
  json parts = json::array();
  const json material = plain(d.uniform(0.3, 0.8));
  for (const Piece& p : pieces) {
    const std::string name = "profile-" + std::to_string(parts.size());
    const double y = y0 + narrow * p.y, width = narrow * p.width;
    if (p.pipe) {
      parts.push_back({{"type", "cylinder"},
                       {"name", name},
                       {"position", {0.0, y, 0.0}},
                       {"radius", 0.5 * width},
                       {"height", kMaxBenchLength},
                       {"lying", true},
                       {"material", material}});
    } else {
      parts.push_back({{"type", "box"},
                       {"name", name},
                       {"position", {0.0, y, p.z}},
                       {"size", {kMaxBenchLength, width, p.height}},
                       {"material", material}});
    }
  }
  return parts;
}

ProceduralCell extrusion(std::uint64_t seed) {
  ProceduralCell cell = start_cell(CellFamily::kExtrusion, seed);
  Draw d(hash_keys(seed, 0xe474ULL));
  const double depth = d.uniform(0.6, 1.2);
  const double y0 = d.uniform(-0.15, 0.15) * depth;
  std::string kind;
  const json profile = extrusion_profile(d, y0, depth, kind);
  Eigen::Isometry3d T;
  double rise = 0.0;
  const double max_depth = SensorModel{}.max_depth_m;
  // Neither end of the 10 m bench (nor its legs, 5 cm in from the ends) may be in range.
  draw_view([&] {
    rise = d.uniform(0.8, 1.6);
    const double x = d.uniform(-0.5, 0.5), tilt = d.angle_deg(40.0, 90.0), azimuth = d.angle_deg(-20.0, 20.0);
    const double roll = d.angle_deg(-5.0, 5.0);
    T = aim_camera(Eigen::Vector3d(x, y0, 0.0), rise / std::sin(tilt), tilt, azimuth, roll);
    return view_reach_x(T, max_depth) < 0.5 * kMaxBenchLength - 0.3;
  });
  cell.bench_height_m = d.uniform(0.75, 1.0);
  cell.camera_height_m = cell.bench_height_m + rise;
  const double albedo = d.uniform(0.3, 0.8);
  json scene = scene_header("extrusion-" + std::to_string(seed));
  scene["bench"] = bench_json(kMaxBenchLength, depth, cell.bench_height_m, 0.04, true, plain(albedo), plain(0.4));
  json walls = json::array();
  if (d.chance(0.5)) {
    const double height = 2.8, y = 0.5 * depth + d.uniform(0.05, 0.6), wall_albedo = d.uniform(0.4, 0.8);
    walls.push_back(wall_json({0.0, y, -cell.bench_height_m + 0.5 * height}, -90.0, 40.0, height, plain(wall_albedo)));
    cell.back_wall = true;
  }
  scene["room"] = {{"floor", true}, {"floor_material", plain(0.3)}, {"floor_size", 40.0}, {"walls", walls}};
  scene["camera"] = camera_json(T);
  scene["objects"] = profile;
  cell.free_translations_world = {Eigen::Vector3d::UnitX()};
  cell.description = "degenerate (extrusion): a straight profile (" + kind + ") along the 10 m bench, camera " +
                     fixed(rise, 2) + " m above the top, tilted " + fixed(rad_to_deg(tilt_of(T)), 0) +
                     " deg; free: translation along the profile (x)";
  return finish(std::move(cell), std::move(scene));
}

json directions_json(const std::vector<Eigen::Vector3d>& directions) {
  json out = json::array();
  for (const Eigen::Vector3d& v : directions) out.push_back({v.x(), v.y(), v.z()});
  return out;
}

std::string names_text(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

std::string to_string(CellFamily family) { return kFamilyNames[static_cast<int>(family)]; }

CellFamily cell_family_from_string(std::string_view name) {
  for (CellFamily f : cell_families()) {
    if (name == to_string(f)) return f;
  }
  throw Error(
      "'" + std::string(name) + "' is not a cell family (families: work-cell, flat-table, floor-only, extrusion)",
      ErrorKind::kUsage);
}

std::vector<CellFamily> cell_families() {
  return {CellFamily::kWorkCell, CellFamily::kFlatTable, CellFamily::kFloorOnly, CellFamily::kExtrusion};
}

nlohmann::json ProceduralCell::facts() const {
  return {{"family", to_string(family)},
          {"seed", seed},
          {"label", label},
          {"degenerate", degenerate},
          {"description", description},
          {"camera_height_m", camera_height_m},
          {"camera_tilt_deg", rad_to_deg(camera_tilt_rad)},
          {"bench_height_m", bench_height_m},
          {"objects", objects},
          {"shelf", shelf},
          {"pegboard", pegboard},
          {"back_wall", back_wall},
          {"people", people},
          {"free_translations_world", directions_json(free_translations_world)},
          {"free_rotations_world", directions_json(free_rotations_world)}};
}

ProceduralCell procedural_cell(CellFamily family, std::uint64_t seed) {
  switch (family) {
    case CellFamily::kWorkCell: return work_cell(seed);
    case CellFamily::kFlatTable: return flat_table(seed);
    case CellFamily::kFloorOnly: return floor_only(seed);
    case CellFamily::kExtrusion: return extrusion(seed);
  }
  throw Error("procedural_cell: unknown family", ErrorKind::kUsage);
}

BenchRearrangement rearrange_bench(const ProceduralCell& cell, std::uint64_t seed) {
  if (cell.degenerate) {
    throw Error("rearrange_bench: cell '" + cell.scene.name +
                    "' is degenerate by construction and has no loose objects to rearrange",
                ErrorKind::kUsage);
  }
  Draw d(hash_keys(seed, 0x4ea44ULL));
  BenchRearrangement out;
  out.scene_json = cell.scene_json;
  out.scene_json["name"] = cell.scene.name + "-rearranged-" + std::to_string(seed);
  json& objects = out.scene_json["objects"];
  BenchLayout layout = BenchLayout::of(cell.scene);

  std::vector<std::size_t> items;  // indices into objects (and cell.scene.objects: the parser keeps the order)
  for (std::size_t i = 0; i < cell.scene.objects.size(); ++i) {
    if (is_item(cell.scene.objects[i].name)) items.push_back(i);
  }
  // Shuffle (Fisher–Yates), then the first ones are removed and the next ones moved.
  for (std::size_t k = items.size(); k > 1; --k) {
    std::swap(items[k - 1], items[static_cast<std::size_t>(d.integer(0, static_cast<int>(k) - 1))]);
  }
  const int n = static_cast<int>(items.size());
  const int moves = n == 0 ? 0 : d.integer(1, std::min(3, n));
  const int removals = d.integer(0, std::min(2, n - moves));
  const int additions = n == 0 ? d.integer(1, 3) : d.integer(0, 2);

  std::vector<std::size_t> erase;
  for (int k = 0; k < removals; ++k) {
    const SceneObject& object = cell.scene.objects[items[static_cast<std::size_t>(k)]];
    layout.remove_item(object.name);
    out.removed.push_back(object.name);
    erase.push_back(items[static_cast<std::size_t>(k)]);
  }
  for (int k = removals; k < removals + moves; ++k) {
    const std::size_t index = items[static_cast<std::size_t>(k)];
    const SceneObject& object = cell.scene.objects[index];
    const ObjectExtent extent = extent_of(object);
    const Eigen::Vector2d from = object.T_parent_object.translation().head<2>();
    layout.remove_item(object.name);
    // Nudged (3-25 cm) where there is room, else put somewhere else on the bench, else left where it was.
    std::optional<Eigen::Vector2d> to = layout.find_place(extent, d, from, 0.25);
    if (!to) to = layout.find_place(extent, d);
    if (!to) {
      layout.add_item(object.name, from, extent);
      continue;
    }
    layout.add_item(object.name, *to, extent);
    json& o = objects[index];
    o["position"] = {to->x(), to->y(), 0.0};
    o["yaw_deg"] = o["yaw_deg"].get<double>() + d.uniform(-40.0, 40.0);
    out.moved.push_back(object.name);
  }
  std::sort(erase.rbegin(), erase.rend());  // highest index first, so the others keep their place
  for (std::size_t index : erase) objects.erase(index);
  json added = json::array();
  place_items(layout, d, additions, "item-added-", added);
  for (json& a : added) {
    out.added.push_back(a["name"].get<std::string>());
    objects.push_back(std::move(a));
  }
  out.description = "bench rearranged: moved " + std::to_string(out.moved.size()) + " (" + names_text(out.moved) +
                    "), removed " + std::to_string(out.removed.size()) + " (" + names_text(out.removed) + "), added " +
                    std::to_string(out.added.size()) + " (" + names_text(out.added) + ")";
  out.scene = scene_from_json(out.scene_json, "procedural cell " + out.scene_json["name"].get<std::string>());
  return out;
}

ScenarioResult cell_scenario(const ProceduralCell& cell, const CellEvents& events, const SimulationOptions& options) {
  if (events.rearrangement && events.rearrangement->scene.name.rfind(cell.scene.name + "-rearranged-", 0) != 0) {
    throw Error("cell_scenario: the rearrangement '" + events.rearrangement->scene.name + "' is not one of cell '" +
                    cell.scene.name + "'",
                ErrorKind::kUsage);
  }
  ScenarioSpec spec;
  spec.name = "procedural-cell";
  spec.variant = cell.label;
  spec.scene = cell.scene.name;
  spec.description = cell.description + (events.rearrangement ? "; " + events.rearrangement->description : "");
  spec.seed = events.seed;
  spec.frames = events.frames;
  spec.camera_motion = events.camera_motion;
  spec.bench_motion = events.bench_motion;
  spec.people_reference = events.people_reference && !cell.scene.people.empty();
  spec.people_current = events.people_current && !cell.scene.people.empty();
  const Scene& current = events.rearrangement ? events.rearrangement->scene : cell.scene;
  ScenarioResult result = run_scenario(cell.scene, current, spec, options);
  result.settings["cell"] = cell.facts();
  if (events.rearrangement) {
    const BenchRearrangement& r = *events.rearrangement;
    result.settings["rearrangement"] = {
        {"moved", r.moved}, {"added", r.added}, {"removed", r.removed}, {"description", r.description}};
  }
  return result;
}

Motion random_bench_shift(std::uint64_t seed) {
  RandomStream random(hash_keys(seed, 0xbe2c4));
  Motion m;
  const double distance = random.uniform(0.0, 0.20), heading = random.uniform(0.0, 2 * M_PI);
  m.translation_m = Eigen::Vector3d(distance * std::cos(heading), distance * std::sin(heading), 0);
  m.rotation_rad = Eigen::Vector3d(0, 0, deg_to_rad(random.uniform(-10.0, 10.0)));
  return m;
}

}  // namespace recal::sim
