#include "recal/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/core/ray_table.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/renderer.hpp"
#include "recal/sim/snapshot.hpp"

namespace recal::sim {
namespace {

constexpr double kMaxDistance = 0.5;                   // [m] largest motion a variant may ask for
constexpr double kMaxAngle = 45.0 * kPi / 180.0;       // [rad]
constexpr std::uint64_t kCurrentFrameKey = 1000000;    // noise and poses of current frames are keyed apart
// Rotation axis of the study's rotation cases (not stated in the study): mostly a pan about the vertical with some
// tilt, as a knocked camera mount turns.
const Eigen::Vector3d kBumpAxis = Eigen::Vector3d(0.4, 0.3, 1.0).normalized();

struct Entry {
  const char* name;
  const char* help;
};
const Entry kScenarios[] = {
    {"static", "nothing changes (people at the bench with variant 'people')"},
    {"camera-bump", "the camera is bumped: MOTION (tx=..,ty=..,rz_deg=..), random[:T,R] or a preset x5 x10 x15 x20 "
                    "xy5 xy10 xy15 xy20 z11 rot-small rot-medium rot-large (default random:0.1,5)"},
    {"bench-shift", "the bench and what is on it are pushed, the room and camera stay: MOTION or push (default)"},
    {"people", "people at the bench move between the recordings"},
    {"object-moved", "an object is knocked: NAME[:MOTION] (default box-small:tx=0.04,rz_deg=10)"},
    {"ir-gain", "the IR gain changes by FACTOR (default 0.6)"},
    {"extra-noise", "the current recording has FACTOR times the axial noise (default 3)"},
    {"full", "study 4.2.2: empty table pushed by hand, people, floor and surroundings in view: MOTION or push"},
    {"no-people", "study 4.2.3: as full, people cropped out"},
    {"no-floor", "study 4.2.4: as no-people, and everything below z = -20 cm cropped"},
    {"no-noise", "study 4.2.5: as no-floor, only the table top left (hand-cleaned cloud)"},
    {"keypoints-x", "study 4.3.2: filled bench, sensor moved X cm along x: 5 10 15 20 (default 10)"},
    {"keypoints-rotation", "study 4.3.3: filled bench, sensor rotated: small medium large (2, 5, 10 deg; default "
                           "medium); large also knocks the parts tray, as happened in the study"},
    {"keypoints-xy", "study 4.3.4: filled bench, sensor moved X cm along x and 10 cm along y: 5 10 15 20 (default 5)"},
    {"keypoints-z", "study 4.3.5: filled bench, sensor moved Z cm up (default 11)"},
};

double number_variant(const std::string& variant, const std::string& context, double lo, double hi) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(variant, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != variant.size() || !std::isfinite(x) || x < lo || x > hi) {
    throw Error(context, "variant '" + variant + "' must be a number in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  }
  return x;
}

Motion translation(double x, double y, double z) {
  Motion m;
  m.translation_m = Eigen::Vector3d(x, y, z);
  return m;
}

Motion camera_preset(const std::string& variant, std::uint64_t seed, const std::string& context) {
  static const std::map<std::string, Motion> presets = [] {
    std::map<std::string, Motion> p;
    for (int cm : {5, 10, 15, 20}) {
      p["x" + std::to_string(cm)] = translation(cm / 100.0, 0, 0);
      p["xy" + std::to_string(cm)] = translation(cm / 100.0, 0.1, 0);
    }
    p["z11"] = translation(0, 0, 0.11);
    const double angles[] = {2.0, 5.0, 10.0};
    const char* names[] = {"rot-small", "rot-medium", "rot-large"};
    for (int k = 0; k < 3; ++k) {
      Motion m;
      m.rotation_rad = deg_to_rad(angles[k]) * kBumpAxis;
      p[names[k]] = m;
    }
    return p;
  }();
  const auto it = presets.find(variant);
  if (it != presets.end()) return it->second;
  return parse_motion(variant, seed, context);
}

Motion bench_preset(const std::string& variant, std::uint64_t seed, const std::string& context) {
  // A push by hand: the study does not give the amount; 8 cm along the bench, 4 cm across, turned 4 degrees.
  if (variant == "push") return parse_motion("tx=0.08,ty=0.04,rz_deg=4", seed, context);
  return parse_motion(variant, seed, context);
}

void check_magnitude(const Motion& m, const std::string& context) {
  if (m.translation_norm_m() > kMaxDistance + 1e-12 || m.angle_rad() > kMaxAngle + 1e-12) {
    throw Error(context, "motion of " + std::to_string(m.translation_norm_m()) + " m and " +
                             std::to_string(rad_to_deg(m.angle_rad())) +
                             " deg is beyond what scenarios simulate (0.5 m, 45 deg)");
  }
}

const char* crop_name(StudyCrop crop) {
  switch (crop) {
    case StudyCrop::kNone: return "none";
    case StudyCrop::kPeople: return "people";
    case StudyCrop::kPeopleFloor: return "people+floor";
    case StudyCrop::kTableOnly: return "table-only";
  }
  return "none";
}

bool name_matches(const std::string& pattern, const std::string& name) {
  if (!pattern.empty() && pattern.back() == '*') return name.rfind(pattern.substr(0, pattern.size() - 1), 0) == 0;
  return pattern == name;
}

Calibration make_calibration(const Scene& scene, const Renderer& renderer) {
  Calibration c;
  c.camera = renderer.intrinsics();
  c.depth_scale_m = scene.sensor.depth_step_m;
  c.invalid_depth_values = {scene.sensor.invalid_depth};
  if (scene.sensor.invalid_depth != 65535) c.invalid_depth_values.push_back(65535);
  c.depth_range_m = std::make_pair(scene.sensor.min_depth_m, scene.sensor.max_depth_m);
  c.T_world_camera = scene.T_world_camera;
  c.workspace_world = scene.workspace_world();
  return c;
}

// The study's hand-cropping, on the depth image: the cut at world z uses the recording's calibration (the study
// cut its clouds in the world frame of the calibration it had).
void apply_crop(StudyCrop crop, double cut_z, const Calibration& calibration, const RayTable& rays,
                const RenderResult& render, SimulatedFrame& out, std::uint16_t invalid) {
  if (crop == StudyCrop::kNone) return;
  DepthImage& depth = out.frame.depth;
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) {
    if (depth.pixels[i] == invalid) continue;
    bool drop = out.people_mask.pixels[i] != 0;
    if (!drop && crop != StudyCrop::kPeople) {
      const int u = static_cast<int>(i % static_cast<std::size_t>(depth.width));
      const int v = static_cast<int>(i / static_cast<std::size_t>(depth.width));
      const Eigen::Vector3d p_camera =
          (depth.pixels[i] * calibration.depth_scale_m) * rays.ray(u, v).cast<double>();
      drop = (calibration.T_world_camera * p_camera).z() < cut_z;
    }
    if (!drop && crop == StudyCrop::kTableOnly) {
      const auto group = static_cast<SurfaceGroup>(render.group.pixels[i]);
      drop = (group != SurfaceGroup::kBench && group != SurfaceGroup::kObject) || render.mixed_mask.pixels[i] != 0;
    }
    if (drop) depth.pixels[i] = invalid;
  }
}

}  // namespace

nlohmann::json pose_json(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d M = T.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return rows;
}

nlohmann::json ScenarioSpec::to_json() const {
  nlohmann::json moved = nlohmann::json::array();
  for (const ObjectMove& m : moved_objects) moved.push_back({{"names", m.names}, {"motion", m.motion.to_json()}});
  return {{"name", name},
          {"variant", variant},
          {"scene", scene},
          {"description", description},
          {"seed", seed},
          {"frames_per_recording", frames},
          {"camera_motion", camera_motion.to_json()},
          {"bench_motion", bench_motion.to_json()},
          {"people_in_reference", people_reference},
          {"people_in_current", people_current},
          {"moved_objects", moved},
          {"ir_gain_current", ir_gain_current},
          {"noise_scale_current", noise_scale_current},
          {"crop", crop_name(crop)},
          {"crop_below_world_z_m", crop_below_world_z_m}};
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const Entry& e : kScenarios) names.emplace_back(e.name);
  return names;
}

std::string scenario_help() {
  std::string out;
  for (const Entry& e : kScenarios) out += std::string("  ") + e.name + ": " + e.help + "\n";
  return out;
}

ScenarioSpec scenario_spec(const std::string& name, const std::string& variant_in, std::uint64_t seed) {
  const std::string context = "scenario " + name;
  ScenarioSpec s;
  s.name = name;
  s.seed = seed;
  std::string variant = variant_in;
  auto describe = [&](const char* fallback) {
    if (variant.empty()) variant = fallback;
    for (const Entry& e : kScenarios) {
      if (name == e.name) s.description = e.help;
    }
  };
  if (name == "static") {
    describe("none");
    if (variant != "none" && variant != "people") throw Error(context, "variant must be 'none' or 'people'");
    s.people_reference = s.people_current = variant == "people";
  } else if (name == "camera-bump") {
    describe("random:0.1,5");
    s.camera_motion = camera_preset(variant, seed, context);
  } else if (name == "bench-shift") {
    describe("push");
    s.bench_motion = bench_preset(variant, seed, context);
  } else if (name == "people") {
    describe("none");
    s.people_reference = s.people_current = true;
  } else if (name == "object-moved") {
    describe("box-small:tx=0.04,rz_deg=10");
    const std::size_t colon = variant.find(':');
    ObjectMove move;
    move.names = variant.substr(0, colon);
    move.motion = colon == std::string::npos ? parse_motion("tx=0.04,rz_deg=10", seed, context)
                                             : parse_motion(variant.substr(colon + 1), seed, context);
    if (move.names.empty()) throw Error(context, "variant must name an object: NAME[:MOTION]");
    check_magnitude(move.motion, context);
    s.moved_objects.push_back(move);
  } else if (name == "ir-gain") {
    describe("0.6");
    s.ir_gain_current = number_variant(variant, context, 0.05, 20.0);
  } else if (name == "extra-noise") {
    describe("3");
    s.noise_scale_current = number_variant(variant, context, 0.0, 100.0);
  } else if (name == "full" || name == "no-people" || name == "no-floor" || name == "no-noise") {
    describe("push");
    s.scene = "empty-table";
    s.bench_motion = bench_preset(variant, seed, context);
    s.people_reference = s.people_current = true;
    s.crop = name == "full"        ? StudyCrop::kNone
             : name == "no-people" ? StudyCrop::kPeople
             : name == "no-floor"  ? StudyCrop::kPeopleFloor
                                   : StudyCrop::kTableOnly;
  } else if (name == "keypoints-x" || name == "keypoints-xy" || name == "keypoints-z") {
    describe(name == "keypoints-x" ? "10" : name == "keypoints-xy" ? "5" : "11");
    const double cm = number_variant(variant, context, -50.0, 50.0);
    s.camera_motion = name == "keypoints-x"    ? translation(cm / 100.0, 0, 0)
                      : name == "keypoints-xy" ? translation(cm / 100.0, 0.1, 0)
                                               : translation(0, 0, cm / 100.0);
  } else if (name == "keypoints-rotation") {
    describe("medium");
    if (variant != "small" && variant != "medium" && variant != "large") {
      throw Error(context, "variant must be small, medium or large");
    }
    s.camera_motion = camera_preset("rot-" + variant, seed, context);
    if (variant == "large") {
      ObjectMove knocked;
      knocked.names = "parts-tray";
      knocked.motion = parse_motion("tx=0.03,ty=-0.02,rz_deg=6", seed, context);
      ObjectMove contents = knocked;
      contents.names = "tray-*";
      s.moved_objects = {knocked, contents};
    }
  } else {
    std::string names;
    for (const Entry& e : kScenarios) names += std::string(names.empty() ? "" : ", ") + e.name;
    throw Error("'" + name + "' is not a scenario (scenarios: " + names + ")");
  }
  s.variant = variant;
  check_magnitude(s.camera_motion, context);
  check_magnitude(s.bench_motion, context);
  return s;
}

GroundTruth SimulatedRecording::ground_truth(const nlohmann::json& scenario) const {
  GroundTruth truth;
  truth.scenario = scenario;
  for (const SimulatedFrame& f : frames) truth.frames.push_back(f.truth);
  return truth;
}

ScenarioResult run_scenario(const Scene& scene, const ScenarioSpec& spec, const SimulationOptions& options) {
  return run_scenario(scene, scene, spec, options);
}

ScenarioResult run_scenario(const Scene& scene, const Scene& current_scene, const ScenarioSpec& spec,
                            const SimulationOptions& options) {
  if (spec.frames < 1 || spec.frames > 100000) throw Error("scenario frames must be in [1, 100000]", ErrorKind::kUsage);
  const Renderer renderer(Intrinsics::kinect_v2(), scene.sensor);
  ScenarioResult result;
  result.spec = spec;
  result.scene_name = scene.name;
  result.reference.calibration = make_calibration(scene, renderer);
  result.current.calibration = result.reference.calibration;

  // Where things are before and after.
  const Eigen::Isometry3d T_room_camera_reference = scene.T_world_camera;
  const Eigen::Isometry3d T_room_camera_current = spec.camera_motion.apply(T_room_camera_reference);
  const Eigen::Isometry3d T_room_bench_current = spec.bench_motion.apply(Eigen::Isometry3d::Identity());
  std::vector<std::pair<std::size_t, Eigen::Isometry3d>> moved;
  for (const ObjectMove& move : spec.moved_objects) {
    std::optional<Eigen::Vector3d> pivot;
    for (std::size_t i = 0; i < current_scene.objects.size(); ++i) {
      if (!name_matches(move.names, current_scene.objects[i].name)) continue;
      const Eigen::Isometry3d& T = current_scene.objects[i].T_parent_object;
      if (!pivot) pivot = T.translation();
      const Eigen::Matrix3d R = so3_exp(move.motion.rotation_rad);
      Eigen::Isometry3d T_new = T;
      T_new.linear() = R * T.linear();
      T_new.translation() = *pivot + R * (T.translation() - *pivot) + move.motion.translation_m;
      moved.emplace_back(i, T_new);
    }
    if (!pivot) {
      throw Error("scenario " + spec.name,
                  "no object in scene '" + current_scene.name + "' matches '" + move.names + "'");
    }
  }

  const bool labels = options.labels || spec.crop == StudyCrop::kTableOnly;
  auto render_recording = [&](bool current, SimulatedRecording& out) {
    const Scene& seen = current ? current_scene : scene;
    for (int k = 0; k < spec.frames; ++k) {
      SceneState state;
      state.T_room_bench = current ? T_room_bench_current : Eigen::Isometry3d::Identity();
      if (current) state.moved_objects = moved;
      const bool people = current ? spec.people_current : spec.people_reference;
      const std::uint64_t key = (current ? kCurrentFrameKey : 0) + static_cast<std::uint64_t>(k);
      if (people) {
        for (std::size_t p = 0; p < seen.people.size(); ++p) {
          state.people.push_back(pose_person(seen.people[p], seen.bench, state.T_room_bench, spec.seed,
                                             static_cast<int>(p), static_cast<int>(key)));
        }
      }
      RenderOptions render_options;
      render_options.seed = spec.seed;
      render_options.frame_key = key;
      render_options.num_threads = options.num_threads;
      render_options.labels = labels;
      if (current) {
        render_options.ir_gain_scale = spec.ir_gain_current;
        render_options.noise_scale = spec.noise_scale_current;
      }
      const Eigen::Isometry3d& T_room_camera = current ? T_room_camera_current : T_room_camera_reference;
      RenderResult render = renderer.render(snapshot(seen, state), T_room_camera, render_options);

      SimulatedFrame frame;
      frame.frame = std::move(render.frame);
      frame.frame.index = k;
      frame.frame.timestamp_s = k / 30.0;  // the Kinect v2 runs at 30 Hz
      frame.people_mask = std::move(render.people_mask);
      frame.truth.index = k;
      frame.truth.T_world_camera = state.T_room_bench.inverse() * T_room_camera;
      frame.truth.T_world_bench = state.T_room_bench;
      apply_crop(spec.crop, spec.crop_below_world_z_m, out.calibration, renderer.rays(), render, frame,
                 scene.sensor.invalid_depth);
      if (options.labels) {
        frame.group = std::move(render.group);
        frame.object_id = std::move(render.object_id);
      }
      out.frames.push_back(std::move(frame));
    }
  };
  render_recording(false, result.reference);
  render_recording(true, result.current);

  result.T_reference_current =
      result.reference.frames[0].truth.T_world_camera.inverse() * result.current.frames[0].truth.T_world_camera;
  result.settings = spec.to_json();
  result.settings["scene"] = scene.name;
  if (current_scene.name != scene.name) result.settings["current_scene"] = current_scene.name;
  result.settings["simulator"] = "recal-sim/1";
  result.settings["T_reference_current"] = pose_json(result.T_reference_current);
  result.settings["T_room_bench_current"] = pose_json(T_room_bench_current);
  result.settings["true_translation_m"] = result.T_reference_current.translation().norm();
  result.settings["true_rotation_deg"] = rad_to_deg(rotation_angle_rad(result.T_reference_current));
  return result;
}

ScenarioResult make_scenario(const std::string& name, const std::string& variant, std::uint64_t seed,
                             const SimulationOptions& options) {
  const ScenarioSpec spec = scenario_spec(name, variant, seed);
  return run_scenario(builtin_scene(spec.scene, 0), spec, options);
}

SimulatedRecording as_sequence(const ScenarioResult& result) {
  SimulatedRecording out;
  out.calibration = result.reference.calibration;
  int index = 0;
  for (const SimulatedRecording* part : {&result.reference, &result.current}) {
    for (const SimulatedFrame& f : part->frames) {
      SimulatedFrame copy = f;
      copy.frame.index = index;
      copy.frame.timestamp_s = index / 30.0;
      copy.truth.index = index;
      out.frames.push_back(std::move(copy));
      ++index;
    }
  }
  return out;
}

}  // namespace recal::sim
