// recal.simulate: the Kinect v2 work-cell simulator (sim/) with ground truth.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "json.hpp"
#include "recal/core/error.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario.hpp"
#include "recal/sim/scenario_writer.hpp"

namespace recal::python {
namespace {

using namespace pybind11::literals;

struct SimulatedRecordingObject {
  CalibrationObject calibration;
  py::list frames;                        ///< recal.Frame
  std::vector<Eigen::Isometry3d> truth;   ///< true T_world_camera per frame
  py::list people_masks;                  ///< (H, W) uint8, 255 = a person
};

struct ScenarioObject {
  std::string name;
  std::string description;
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
  nlohmann::json settings;
  SimulatedRecordingObject reference;
  SimulatedRecordingObject current;
};

SimulatedRecordingObject to_python_recording(sim::SimulatedRecording&& recording) {
  SimulatedRecordingObject r;
  r.calibration = CalibrationObject{recording.calibration, ""};
  for (sim::SimulatedFrame& f : recording.frames) {
    r.truth.push_back(f.truth.T_world_camera);
    const GrayImage& mask = f.people_mask;
    r.people_masks.append(adopt<std::uint8_t>(std::move(f.people_mask.pixels), {mask.height, mask.width}));
    r.frames.append(py::cast(std::move(f.frame)));
  }
  return r;
}

ScenarioObject simulate(const std::string& scenario, const std::string& variant, std::uint64_t seed, int frames,
                        const std::optional<std::string>& scene, std::uint64_t scene_seed,
                        const std::optional<std::string>& out, bool sequence, int num_threads) {
  if (frames < 1 || frames > 10000) throw Error("frames must be in [1, 10000]", ErrorKind::kUsage);
  if (num_threads < 0) throw Error("num_threads must be >= 0 (0: all cores)", ErrorKind::kUsage);
  sim::ScenarioResult result;
  {
    py::gil_scoped_release unlocked;
    sim::ScenarioSpec spec = sim::scenario_spec(scenario, variant, seed);
    spec.frames = frames;
    const sim::Scene cell = sim::load_scene(scene.value_or(spec.scene), scene_seed);
    sim::SimulationOptions options;
    options.num_threads = num_threads;
    result = sim::run_scenario(cell, spec, options);
    if (out) {
      if (sequence) {
        sim::write_sequence(result, *out);
      } else {
        sim::write_scenario(result, *out);
      }
    }
  }
  ScenarioObject s;
  s.name = result.spec.name;
  s.description = result.spec.description;
  s.T_reference_current = result.T_reference_current;
  s.settings = result.settings;
  s.reference = to_python_recording(std::move(result.reference));
  s.current = to_python_recording(std::move(result.current));
  return s;
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<SimulatedRecordingObject>(m, "SimulatedRecording",
                                       "Frames of a simulated Kinect v2 with their truth. `calibration` is what the "
                                       "system knows: for the current recording, the stale calibration.")
      .def_readonly("calibration", &SimulatedRecordingObject::calibration)
      .def_readonly("frames", &SimulatedRecordingObject::frames, "recal.Frame per frame")
      .def_property_readonly(
          "truth",
          [](const SimulatedRecordingObject& r) {
            py::list poses;
            for (const Eigen::Isometry3d& T : r.truth) poses.append(to_numpy(T));
            return poses;
          },
          "the true T_world_camera (4x4) of each frame")
      .def_readonly("people_masks", &SimulatedRecordingObject::people_masks, "(H, W) uint8 per frame, 255 = a person")
      .def("__len__", [](const SimulatedRecordingObject& r) { return r.frames.size(); });

  py::class_<ScenarioObject>(m, "Scenario", "A reference and a current recording of a simulated cell, with truth.")
      .def_readonly("name", &ScenarioObject::name)
      .def_readonly("description", &ScenarioObject::description)
      .def_readonly("reference", &ScenarioObject::reference)
      .def_readonly("current", &ScenarioObject::current)
      .def_property_readonly("T_reference_current", [](const ScenarioObject& s) { return to_numpy(s.T_reference_current); },
                             "the camera's true motion: what registering current onto reference must find (4x4)")
      .def_property_readonly("settings", [](const ScenarioObject& s) { return to_python(s.settings); },
                             "the scenario's facts (ground_truth.json's 'scenario')")
      .def("__repr__", [](const ScenarioObject& s) { return "recal.Scenario(" + s.name + ": " + s.description + ")"; });

  m.def("scenario_names", &sim::scenario_names, "The simulator's scenario names (recal.scenario_help() describes them).");
  m.def("scenario_help", &sim::scenario_help, "One line per scenario with its variants.");
  m.def("simulate", &simulate, "scenario"_a, "variant"_a = "", py::kw_only(), "seed"_a = 1, "frames"_a = 1,
        "scene"_a = py::none(), "scene_seed"_a = 0, "out"_a = py::none(), "sequence"_a = false, "num_threads"_a = 1,
        "Renders a scenario of the simulated Kinect v2 work cell (docs/SIMULATOR.md), as `recal simulate` does: "
        "e.g. simulate('camera-bump', 'tx=0.05,rz_deg=3'). scene: a built-in cell ('empty-table', 'filled-bench', "
        "'cluttered-bench') or a scene JSON file (default: the scenario's own). out: also write OUT/reference and "
        "OUT/current (or, with sequence, one recording) with ground_truth.json. num_threads: render threads (0: all; "
        "results do not depend on it). Returns a Scenario. The GIL is released while it renders.");
}

}  // namespace recal::python
