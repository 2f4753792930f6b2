#pragma once
// Scenarios with ground truth: a reference recording taken at calibration time and a current recording after
// something happened (the camera was bumped, the bench pushed, people moved, an object knocked, the IR gain
// changed), each frame with its true T_world_camera. Everything is in memory; scenario_writer.hpp puts it on disk.
//
// Named scenarios (scenario_names(); docs/SIMULATOR.md lists variants and defaults):
//   static, camera-bump, bench-shift, people, object-moved, ir-gain, extra-noise, and the study's cases
//   full, no-people, no-floor, no-noise (empty table moved by hand, section 4.2) and
//   keypoints-x, keypoints-rotation, keypoints-xy, keypoints-z (filled bench, sensor moved, section 4.3).
//
// Determinism: a scenario is a pure function of (scene, spec); num_threads never changes a byte.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/image.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/motion.hpp"
#include "recal/sim/scene.hpp"

namespace recal::sim {

/// The study's hand-cropping of its phase-2 clouds, applied to the depth images (pixels become invalid).
enum class StudyCrop {
  kNone,
  kPeople,       ///< people removed (4.2.3)
  kPeopleFloor,  ///< people and everything below world z = crop_below_world_z_m removed (4.2.4)
  kTableOnly,    ///< additionally everything that is not the bench top or an object on it, and mixed pixels (4.2.5)
};

/// Objects knocked between reference and current: every object whose name matches (exact, or a prefix ending in
/// '*') moves rigidly with `motion`, rotating about the first match's origin. Translation in bench axes.
struct ObjectMove {
  std::string names;
  Motion motion;
};

struct ScenarioSpec {
  std::string name;
  std::string variant;                ///< the variant as resolved (defaults filled in)
  std::string scene = "filled-bench";  ///< the built-in cell it is defined on (callers may render another)
  std::string description;            ///< one line for reports
  std::uint64_t seed = 1;             ///< noise, people's motion, random motions
  int frames = 1;                     ///< frames per recording
  Motion camera_motion;               ///< camera bump, in room axes about the camera centre
  Motion bench_motion;                ///< bench push, in room axes about the bench origin
  bool people_reference = false;      ///< people in view in the reference recording
  bool people_current = false;        ///< people in view in the current recording
  std::vector<ObjectMove> moved_objects;
  double ir_gain_current = 1.0;       ///< IR gain of the current recording relative to the reference
  double noise_scale_current = 1.0;   ///< axial noise multiplier of the current recording
  StudyCrop crop = StudyCrop::kNone;
  double crop_below_world_z_m = -0.2; ///< the study's floor cut (z = 0 at the table top)

  nlohmann::json to_json() const;
};

/// Every scenario name, and a one-line description of each with its variants.
std::vector<std::string> scenario_names();
std::string scenario_help();

/// The spec of a named scenario; `variant` empty takes the default. Throws recal::Error (kBadInput) naming the
/// scenario or the variant for an unknown name, a malformed variant, or a motion beyond 0.5 m or 45 degrees.
ScenarioSpec scenario_spec(const std::string& name, const std::string& variant = "", std::uint64_t seed = 1);

struct SimulatedFrame {
  Frame frame;
  GrayImage people_mask;  ///< 255 where a person contributes to the pixel
  FrameTruth truth;       ///< index, true T_world_camera, T_world_bench (the bench in the calibration-time world)
  Image<std::uint8_t> group;       ///< SurfaceGroup per pixel (SimulationOptions::labels)
  Image<std::uint16_t> object_id;  ///< 1 + index into Scene::objects (SimulationOptions::labels)
};

struct SimulatedRecording {
  /// What the system knows: the intrinsics, depth scale and range, the workspace, and T_world_camera as calibrated
  /// (the reference pose; for the current recording this is the stale calibration recal must correct).
  Calibration calibration;
  std::vector<SimulatedFrame> frames;

  /// The ground truth of every frame (people_mask paths empty until written) with `scenario` as its facts.
  GroundTruth ground_truth(const nlohmann::json& scenario) const;
};

struct ScenarioResult {
  ScenarioSpec spec;
  std::string scene_name;
  SimulatedRecording reference;
  SimulatedRecording current;
  /// The camera's true motion in the world frame, frame 0 of each recording: T_world_reference^-1 T_world_current,
  /// i.e. what registering current (source) onto reference (target) must find.
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
  nlohmann::json settings;  ///< the "scenario" object of ground_truth.json
};

struct SimulationOptions {
  int num_threads = 1;  ///< per frame; results do not depend on it
  bool labels = false;  ///< keep per-pixel group and object ids
};

ScenarioResult run_scenario(const Scene& scene, const ScenarioSpec& spec, const SimulationOptions& options = {});
/// A scenario whose current recording shows `current_scene` (e.g. the same cell with its bench rearranged): objects,
/// bench, room and people of each recording come from its own scene; the camera, its calibration and the sensor
/// are the reference scene's (current_scene.T_world_camera and .sensor are not used), and spec.moved_objects name
/// objects of the current scene. With current_scene == reference_scene this is run_scenario(scene, spec).
ScenarioResult run_scenario(const Scene& reference_scene, const Scene& current_scene, const ScenarioSpec& spec,
                            const SimulationOptions& options = {});
/// run_scenario on the spec's own built-in scene (canonical layout).
ScenarioResult make_scenario(const std::string& name, const std::string& variant = "", std::uint64_t seed = 1,
                             const SimulationOptions& options = {});

/// Reference frames followed by current frames as one recording (re-indexed from 0, calibration of the
/// reference): a stream in which the change happens at frame `reference.frames.size()`.
SimulatedRecording as_sequence(const ScenarioResult& result);

/// A 4x4 row-major nested array, as in calibration.json.
nlohmann::json pose_json(const Eigen::Isometry3d& T);

}  // namespace recal::sim
