// recal demo: the main job end to end on a simulated work cell - a filled workbench with people at it, the camera
// bumped by a seeded motion, the bump monitor watching the stream, the recalibration on the first quiet frame,
// a table of the result and before/after pictures.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <opencv2/core/utility.hpp>

#include "commands.hpp"
#include "overlay.hpp"
#include "recal/core/error.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/pipeline/verdict_advice.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario.hpp"
#include "recal/sim/scenario_writer.hpp"
#include "text_format.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string out = "recal-demo";
  std::uint64_t seed = 1;
  double translation_m = 0.05;
  double rotation_deg = 3.0;
  int frames = 4;
  int threads = 1;
};

int run_demo(const DemoOptions& o) {
  if (!(o.translation_m >= 0 && o.translation_m <= 0.5) || !(o.rotation_deg >= 0 && o.rotation_deg <= 45)) {
    throw Error("demo: --translation-m must be in [0, 0.5] and --rotation-deg in [0, 45]", ErrorKind::kUsage);
  }
  const fs::path out = o.out;
  fs::create_directories(out);

  // 1. The cell: reference frames at calibration time, then the camera is knocked; people keep working.
  std::cout << "simulating a filled workbench with people, camera bumped by " << fixed(1e3 * o.translation_m, 0)
            << " mm / " << fixed(o.rotation_deg, 1) << " deg (seed " << o.seed << ") ..." << std::endl;
  sim::ScenarioSpec spec =
      sim::scenario_spec("camera-bump", "random:" + std::to_string(o.translation_m) + "," + std::to_string(o.rotation_deg), o.seed);
  spec.frames = o.frames;
  spec.people_reference = spec.people_current = true;
  sim::SimulationOptions simulation;
  simulation.num_threads = o.threads;
  const sim::ScenarioResult scenario = sim::run_scenario(sim::builtin_scene("filled-bench"), spec, simulation);
  sim::write_sequence(scenario, out / "recording");
  // 2. What recal keeps from calibration time, anchored at the pose the reference frames were captured at.
  std::vector<Frame> reference_frames;
  for (const auto& f : scenario.reference.frames) reference_frames.push_back(f.frame);
  Calibration calibration = scenario.reference.calibration;
  calibration.reference = ReferenceAnchor{calibration.T_world_camera, frame_checksum(reference_frames.front())};
  cv::setNumThreads(o.threads);  // OpenCV's pool (tone map, blurs) within --threads as well
  ReferenceOptions reference_options;
  reference_options.num_threads = o.threads;
  const auto reference = std::make_shared<const ReferenceModel>(calibration, reference_frames, reference_options);
  write_calibration(out / "calibration.json", calibration);

  // 3. The monitor watches the stream; the recalibration runs once the move has settled.
  const sim::SimulatedRecording stream = sim::as_sequence(scenario);
  BumpMonitor monitor(reference);
  RecalibrationOptions options;
  options.num_threads = o.threads;
  const Recalibrator recalibrator(reference, options);
  std::optional<RecalibrationResult> result;
  const Frame* recalibrated_frame = nullptr;
  double monitor_ms = 0;
  std::cout << "\nmonitor:\n";
  for (const auto& f : stream.frames) {
    const MonitorObservation observation = monitor.observe(f.frame);
    monitor_ms = std::max(monitor_ms, observation.time_ms);
    std::cout << "  frame " << f.frame.index << ": " << to_string(observation.state)
              << (observation.event ? "  << bump confirmed" : "") << '\n';
    if (observation.state == MonitorState::kSettled && !result) {
      result = recalibrator.recalibrate(f.frame);
      recalibrated_frame = &f.frame;
      break;
    }
  }
  if (!result) {
    std::cout << "\nthe monitor did not see the scene settle after a bump; nothing recalibrated\n";
    return kExitRejected;
  }

  // 4. The table. The first recalibration of a process also pays for its first touch of memory and code; the same
  // frame again shows what one costs in a process that has recalibrated before (a monitor's next bump).
  const Eigen::Isometry3d& truth = scenario.T_reference_current;
  const RecalibrationResult& r = *result;
  const double again_ms = recalibrator.recalibrate(*recalibrated_frame).timings.total_ms;
  const double error_mm = 1e3 * translation_distance_m(r.T_reference_current, truth);
  const double error_deg = rad_to_deg(rotation_distance_rad(r.T_reference_current, truth));
  std::cout << "\n                 translation [mm]   rotation [deg]\n"
            << "  true motion    " << std::setw(16) << fixed(1e3 * truth.translation().norm(), 3) << std::setw(17)
            << fixed(rad_to_deg(rotation_angle_rad(truth)), 4) << '\n'
            << "  estimated      " << std::setw(16) << fixed(1e3 * r.translation_change_m, 3) << std::setw(17)
            << fixed(r.rotation_change_deg, 4) << '\n'
            << "  error          " << std::setw(16) << fixed(error_mm, 3) << std::setw(17) << fixed(error_deg, 4)
            << "\n\n  verdict        " << (r.accepted ? "ACCEPTED" : "REJECTED (" + to_string(r.reason) + ")")
            << "\n  because        " << r.explanation
            << (r.accepted ? "" : "\n  next step      " + next_step(r.reason))
            << "\n  mode           " << to_string(r.mode)
            << ", coarse from " << to_string(r.coarse_source) << "\n\n  time [ms]      monitor " << fixed(monitor_ms, 2)
            << " per frame; recalibration " << fixed(r.timings.total_ms, 1) << " = prepare "
            << fixed(r.timings.prepare_ms, 1) << " + coarse " << fixed(r.timings.coarse_ms, 1) << " + mode "
            << fixed(r.timings.mode_ms, 1) << " + fine " << fixed(r.timings.fine_ms, 1) << " + verdict "
            << fixed(r.timings.verdict_ms, 1) << "\n                 (the process's first; the same frame again: "
            << fixed(again_ms, 1) << ")\n";

  // 5. The calibration store and the pictures.
  if (r.accepted) {
    RecalibrationRecord record;
    record.reference_recording = record.current_recording = (out / "recording").string();
    record.current_frame = recalibrated_frame->index;
    record.current_frame_checksum = frame_checksum(*recalibrated_frame);
    CalibrationStore(out / "calibration.json").commit(updated_calibration(calibration, r.T_world_camera, record));
  }
  const PointCloud reference_world = backproject(reference_frames.front(), calibration, calibration.T_world_camera);
  const PointCloud before = backproject(*recalibrated_frame, calibration, calibration.T_world_camera);
  const PointCloud after = backproject(*recalibrated_frame, calibration, r.T_world_camera);
  AlignedBox region;
  region.min = Eigen::Vector3d(-1.1, -0.75, -0.95);
  region.max = Eigen::Vector3d(1.1, 0.75, 0.75);
  write_overlay(out / "top_before.png", reference_world, before, region, OverlayView::kTop,
                "top view, before: the stale calibration");
  write_overlay(out / "top_after.png", reference_world, after, region, OverlayView::kTop,
                "top view, after: recalibrated");
  write_overlay(out / "side_before.png", reference_world, before, region, OverlayView::kSide,
                "side view, before: the stale calibration");
  write_overlay(out / "side_after.png", reference_world, after, region, OverlayView::kSide,
                "side view, after: recalibrated");
  std::cout << "\nwrote " << (out / "recording").string() << " (the simulated stream), "
            << (out / "calibration.json").string() << (r.accepted ? " (recalibrated; the old one is in calibration_history/)" : "")
            << "\n  and top_before.png, top_after.png, side_before.png, side_after.png in " << out.string()
            << "\nthe same with the CLI:\n  recal monitor --reference " << (out / "recording").string()
            << " --reference-frames " << o.frames << " --stream " << (out / "recording").string() << " --recalibrate\n";
  return r.accepted && error_mm < 5 && error_deg < 0.25 ? kExitSuccess : kExitRejected;
}

}  // namespace

Command add_demo_command(CLI::App& parent) {
  auto options = std::make_shared<DemoOptions>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "demo",
      "The main job on a simulated cell: bump the camera, detect it, recalibrate, show the result (no arguments\n"
      "needed; writes pictures and the recording to --out).");
  app->add_option("--out", options->out, "Output folder")->capture_default_str();
  app->add_option("--seed", options->seed, "Seed of the bump and the noise")->capture_default_str();
  app->add_option("--translation-m", options->translation_m, "Size of the bump's translation [m]")
      ->capture_default_str();
  app->add_option("--rotation-deg", options->rotation_deg, "Size of the bump's rotation [deg]")->capture_default_str();
  app->add_option("--frames", options->frames, "Frames before and after the bump")
      ->check(CLI::Range(3, 50))
      ->capture_default_str();
  app->add_option("--threads", options->threads, "Threads")->check(CLI::Range(1, 256));
  command.app = app;
  command.run = [options] { return run_demo(*options); };
  return command;
}

}  // namespace recal::cli
