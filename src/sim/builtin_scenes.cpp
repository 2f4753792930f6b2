#include "recal/sim/builtin_scenes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "recal/core/error.hpp"
#include "recal/sim/random.hpp"
#include "recal/sim/scene_json.hpp"

namespace recal::sim {
namespace {

using nlohmann::json;

// Builds the object list of a cell; with a non-zero seed, free-standing items are jittered and every material gets a
// seed of its own.
class CellWriter {
 public:
  explicit CellWriter(std::uint64_t seed) : seed_(seed), random_(hash_keys(seed, 0xce11ULL)) {}

  // An object that stands freely on the bench (jittered by seeded variations). Returns it for extra fields.
  json& free(const std::string& type, const std::string& name, double x, double y, double yaw_deg = 0.0) {
    if (seed_ != 0) {
      x += random_.uniform(-0.02, 0.02);
      y += random_.uniform(-0.02, 0.02);
      yaw_deg += random_.uniform(-8.0, 8.0);
    }
    return fixed(type, name, {x, y, 0.0}, {0.0, 0.0, yaw_deg});
  }
  // An object whose place is fixed (mounted, stacked, inside another).
  json& fixed(const std::string& type, const std::string& name, const std::vector<double>& position,
              const std::vector<double>& rpy_deg = {0.0, 0.0, 0.0}) {
    json o = {{"type", type}, {"name", name}, {"position", position}};
    if (rpy_deg[0] != 0.0 || rpy_deg[1] != 0.0) {
      o["rpy_deg"] = rpy_deg;
    } else if (rpy_deg[2] != 0.0) {
      o["yaw_deg"] = rpy_deg[2];
    }
    objects_.push_back(o);
    return objects_.back();
  }
  // A material preset, with overrides, seeded for variations.
  json material(const std::string& preset, json overrides = json::object()) {
    overrides["preset"] = preset;
    if (seed_ != 0) overrides["seed"] = static_cast<std::uint32_t>(random_.next_u64() & 0xffffffffULL);
    return overrides;
  }
  RandomStream& random() { return random_; }
  std::uint64_t seed() const { return seed_; }
  json& objects() { return objects_; }

 private:
  std::uint64_t seed_;
  RandomStream random_;
  json objects_ = json::array();
};

json room_json() {
  return {{"floor", true},
          {"floor_material", "concrete"},
          {"floor_size", 8.0},
          {"walls", json::array({{{"center", {0.0, 1.6, 0.35}}, {"facing_deg", -90.0}, {"width", 6.0},
                                  {"height", 2.5}, {"material", "wall"}}})}};
}

// Things in the room that do not move with the bench: a cabinet, a floor bin, floor marking tape.
void add_room_items(CellWriter& w) {
  w.fixed("box", "cabinet", {1.3, 0.3, -0.9})["size"] = {0.5, 0.6, 1.1};
  w.objects().back()["attached"] = "room";
  w.objects().back()["material"] = w.material("plastic-grey");
  json& bin = w.fixed("bin", "floor-bin", {-1.25, -0.45, -0.9});
  bin["attached"] = "room";
  bin["size"] = {0.4, 0.3, 0.35};
  bin["material"] = w.material("plastic-dark");
  json& tape = w.fixed("box", "floor-tape", {0.0, -1.0, -0.9});
  tape["attached"] = "room";
  tape["size"] = {2.0, 0.05, 0.001};
  tape["material"] = w.material("hazard-stripes");
}

json people_json(std::uint64_t seed) {
  RandomStream r(hash_keys(seed, 0x9e091eULL));
  const double jx = seed != 0 ? r.uniform(-0.1, 0.1) : 0.0;
  return json::array({{{"name", "operator-left"}, {"position", {-0.35 + jx, -0.8}}, {"facing_deg", 88.0},
                       {"height", 1.78}, {"clothing", "fabric"}},
                      {{"name", "operator-right"}, {"position", {0.45 - jx, -0.78}}, {"facing_deg", 100.0},
                       {"height", 1.68}, {"clothing", "fabric-dark"}}});
}

json base_cell(const std::string& name, const std::string& top_material, std::uint64_t seed) {
  return {{"format", "recal-scene/1"},
          {"name", name},
          {"bench", {{"length", 1.6}, {"depth", 0.8}, {"height", 0.9}, {"top_thickness", 0.04}, {"legs", true},
                     {"top_material", top_material}, {"frame_material", "metal"}}},
          {"room", room_json()},
          {"camera", {{"position", {0.0, -0.2, 1.4}}, {"look_at", {0.0, 0.1, 0.0}}}},
          {"people", people_json(seed)}};
}

void add_filled_bench(CellWriter& w) {
  // Back: a pegboard with tools, a poster and a code; storage bins; labelled boxes; a shelf with bins.
  w.fixed("pegboard", "pegboard", {0.0, 0.385, 0.0})["width"] = 1.4;
  const double face = 0.375;  // front face of the pegboard
  const std::vector<double> upright = {90.0, -90.0, 0.0}, flat_on_board = {90.0, 0.0, 0.0};
  w.fixed("wrench", "wrench-hanging-1", {-0.52, face, 0.3}, upright)["length"] = 0.22;
  w.fixed("wrench", "wrench-hanging-2", {-0.44, face, 0.32}, upright)["length"] = 0.18;
  w.fixed("screwdriver", "screwdriver-hanging", {-0.3, face, 0.34}, upright)["material"] = w.material("plastic-bright");
  w.fixed("hammer", "hammer-hanging", {0.02, face, 0.47}, flat_on_board);
  w.fixed("sheet", "poster", {0.3, face, 0.28}, flat_on_board)["material"] = w.material("printed", {{"scale", 0.02}});
  w.fixed("sheet", "code-card", {-0.12, face, 0.5}, flat_on_board)["size"] = {0.1, 0.1};
  w.objects().back()["material"] = w.material("code", {{"scale", 0.009}});

  const char* bin_albedo_names[] = {"bin-dark", "bin-bright", "bin-grey"};
  const double bin_albedo[] = {0.12, 0.62, 0.3};
  for (int k = 0; k < 3; ++k) {
    json& bin = w.free("bin", bin_albedo_names[k], -0.64 + 0.14 * k, 0.23);
    bin["size"] = {0.13, 0.22, 0.12};
    bin["material"] = w.material("bin", {{"albedo", bin_albedo[k]}});
  }
  json& large = w.free("box", "box-large", -0.05, 0.22);
  large["size"] = {0.3, 0.2, 0.15};
  large["material"] = w.material("cardboard");
  json& small = w.free("box", "box-small", 0.22, 0.19, 20.0);
  small["size"] = {0.18, 0.12, 0.1};
  small["material"] = w.material("cardboard", {{"density", 0.8}});

  json& shelf = w.fixed("shelf", "shelf", {0.6, 0.25, 0.0});
  shelf["size"] = {0.34, 0.22, 0.5};
  shelf["material"] = w.material("wood-dark");
  const double middle = 0.009 + 0.5 * (0.5 - 0.018) + 0.009;  // top of the middle board
  for (int k = 0; k < 2; ++k) {
    json& bin = w.fixed("bin", k == 0 ? "shelf-bin-1" : "shelf-bin-2", {0.53 + 0.14 * k, 0.25, middle});
    bin["size"] = {0.12, 0.18, 0.1};
    bin["material"] = w.material("bin", {{"albedo", k == 0 ? 0.45 : 0.2}});
  }
  json& stock = w.fixed("box", "shelf-box", {0.6, 0.25, 0.018});
  stock["size"] = {0.25, 0.18, 0.12};
  stock["material"] = w.material("cardboard", {{"density", 0.9}});
  json& jar = w.fixed("cylinder", "shelf-jar", {0.56, 0.25, 0.5});
  jar["radius"] = 0.05;
  jar["height"] = 0.15;
  jar["material"] = w.material("printed", {{"scale", 0.015}});

  // Front: the round container bottom-left, papers, a tray of parts, a cutting mat with tools, a can.
  json& container = w.free("cylinder", "round-container", -0.6, -0.2);
  container["radius"] = 0.08;
  container["height"] = 0.12;
  container["material"] = w.material("printed", {{"scale", 0.018}, {"albedo", 0.7}});
  json& lid = w.fixed("cylinder", "round-container-lid", {container["position"][0].get<double>(),
                                                         container["position"][1].get<double>(), 0.12});
  lid["radius"] = 0.082;
  lid["height"] = 0.015;
  lid["material"] = w.material("plastic-dark");
  w.free("sheet", "work-instruction", -0.32, -0.2, 80.0)["material"] = w.material("printed");
  json& tray = w.free("tray", "parts-tray", 0.0, -0.15);
  tray["size"] = {0.32, 0.22, 0.035};
  const double tx = tray["position"][0].get<double>(), ty = tray["position"][1].get<double>();
  const double part_xy[6][2] = {{-0.1, -0.05}, {-0.05, 0.05}, {0.0, -0.04}, {0.06, 0.04}, {0.1, -0.05}, {0.11, 0.06}};
  for (int k = 0; k < 6; ++k) {
    const std::vector<double> p = {tx + part_xy[k][0], ty + part_xy[k][1], 0.004};
    if (k % 2 == 0) {
      json& bolt = w.fixed("cylinder", "tray-bolt-" + std::to_string(k / 2), p);
      bolt["radius"] = 0.012;
      bolt["height"] = 0.03;
      bolt["material"] = w.material("metal");
    } else {
      json& block = w.fixed("box", "tray-block-" + std::to_string(k / 2), p, {0.0, 0.0, 25.0 * k});
      block["size"] = {0.04, 0.025, 0.018};
      block["material"] = w.material(k == 3 ? "plastic-dark" : "plastic-bright");
    }
  }
  json& mat = w.free("box", "cutting-mat", 0.45, -0.17);
  mat["size"] = {0.45, 0.3, 0.003};
  mat["material"] = w.material("cutting-mat");
  w.free("wrench", "wrench", 0.38, -0.12, 30.0)["position"][2] = 0.003;
  w.free("screwdriver", "screwdriver", 0.55, -0.26, -10.0)["position"][2] = 0.003;
  json& hammer = w.free("hammer", "hammer", 0.63, -0.12, 80.0);
  hammer["position"][2] = 0.003;
  hammer["length"] = 0.28;
  json& can = w.free("cylinder", "can", 0.19, 0.03);
  can["radius"] = 0.035;
  can["height"] = 0.11;
  can["material"] = w.material("barcode", {{"scale", 0.002}});
  json& tape = w.fixed("box", "edge-tape", {-0.3, -0.385, 0.0});
  tape["size"] = {0.4, 0.02, 0.001};
  tape["material"] = w.material("retro-tape");
}

// A seeded scatter of small items in the free front part of the bench; items may lie on the cutting mat.
void add_clutter(CellWriter& w, int count) {
  // Footprints (x, y, radius) already taken in the front half: container, can, the tools on the mat.
  std::vector<std::array<double, 3>> taken = {{-0.6, -0.2, 0.1},   {0.19, 0.03, 0.045}, {0.38, -0.12, 0.11},
                                              {0.55, -0.26, 0.11}, {0.63, -0.12, 0.14}};
  const char* materials[] = {"cardboard", "plastic-bright", "plastic-dark", "metal", "printed",
                             "code",      "rubber-black",   "foam",         "checker", "plastic-grey"};
  RandomStream& r = w.random();
  int placed = 0;
  for (int attempt = 0; attempt < 4000 && placed < count; ++attempt) {
    const double x = r.uniform(-0.76, 0.76), y = r.uniform(-0.37, 0.08);
    const int kind = static_cast<int>(r.below(7));
    const double radius = kind == 2 || kind == 3 ? 0.08 : 0.045;
    bool free_spot = std::abs(x) > 0.16 + radius || std::abs(y + 0.15) > 0.11 + radius;  // the parts tray
    for (const auto& t : taken) free_spot = free_spot && std::hypot(x - t[0], y - t[1]) > radius + t[2];
    if (!free_spot) continue;
    taken.push_back({x, y, radius});
    const bool on_mat = std::abs(x - 0.45) < 0.225 && std::abs(y + 0.17) < 0.15;
    const std::string name = "clutter-" + std::to_string(placed++);
    const std::vector<double> position = {x, y, on_mat ? 0.003 : 0.0};
    const std::vector<double> yaw = {0.0, 0.0, r.uniform(-180.0, 180.0)};
    const std::string material = materials[r.below(10)];
    json* o = nullptr;
    switch (kind) {
      case 0:
        o = &w.fixed("box", name, position, yaw);
        (*o)["size"] = {r.uniform(0.03, 0.07), r.uniform(0.03, 0.07), r.uniform(0.015, 0.1)};
        break;
      case 1:
        o = &w.fixed("cylinder", name, position, yaw);
        (*o)["radius"] = r.uniform(0.01, 0.035);
        (*o)["height"] = r.uniform(0.02, 0.12);
        break;
      case 2:
        o = &w.fixed("screwdriver", name, position, yaw);
        (*o)["length"] = r.uniform(0.12, 0.16);
        break;
      case 3:
        o = &w.fixed("wrench", name, position, yaw);
        (*o)["length"] = r.uniform(0.12, 0.16);
        break;
      case 4:
        o = &w.fixed("sheet", name, position, yaw);
        (*o)["size"] = {r.uniform(0.05, 0.07), r.uniform(0.05, 0.07)};
        break;
      case 5:
        o = &w.fixed("sphere", name, position, yaw);
        (*o)["radius"] = r.uniform(0.015, 0.035);
        break;
      default:
        o = &w.fixed("bin", name, position, yaw);
        (*o)["size"] = {0.07, 0.06, 0.05};
        break;
    }
    (*o)["material"] = w.material(material);
  }
}

}  // namespace

std::vector<std::string> builtin_scene_names() { return {"empty-table", "filled-bench", "cluttered-bench"}; }

bool is_builtin_scene(const std::string& name) {
  const std::vector<std::string> names = builtin_scene_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

json builtin_scene_json(const std::string& name, std::uint64_t seed) {
  if (!is_builtin_scene(name)) {
    throw Error("'" + name + "' is not a built-in scene (built-ins: empty-table, filled-bench, cluttered-bench)");
  }
  CellWriter w(seed);
  json cell = base_cell(name, name == "empty-table" ? "laminate" : "wood", seed);
  if (name != "empty-table") add_filled_bench(w);
  if (name == "cluttered-bench") add_clutter(w, 26);
  add_room_items(w);
  cell["objects"] = w.objects();
  return cell;
}

Scene builtin_scene(const std::string& name, std::uint64_t seed) {
  return scene_from_json(builtin_scene_json(name, seed), "built-in scene " + name);
}

Scene load_scene(const std::string& name_or_file, std::uint64_t seed) {
  if (is_builtin_scene(name_or_file)) return builtin_scene(name_or_file, seed);
  if (!std::filesystem::exists(name_or_file)) {
    throw Error(name_or_file,
                "is neither a built-in scene (empty-table, filled-bench, cluttered-bench) nor an existing file");
  }
  return read_scene(name_or_file);
}

}  // namespace recal::sim
