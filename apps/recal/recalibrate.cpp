// recal recalibrate: the new extrinsic of a bumped camera (or a moved bench) from a current frame and the
// reference recording of calibration time, with a verdict; optionally written to the calibration store.
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "agreement_picture.hpp"
#include "commands.hpp"
#include "export.hpp"
#include "frame_choice.hpp"
#include "pipeline_options.hpp"
#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/pipeline/result_json.hpp"
#include "recal/pipeline/verdict_advice.hpp"
#include "verdict_output.hpp"

namespace recal::cli {
namespace {

struct RecalibrateOptions {
  PipelineOptions pipeline;
  std::string current;
  std::optional<int> frame;  // none: the current recording's first frame
  std::string out;
  std::string export_format;  // empty: no export beside --out
  std::string agreement_png;  // empty: no picture
  bool json = false;
};

// What was done with the new calibration: written (and where the previous one went), not asked for, or failed.
struct Written {
  std::string file;           ///< --out, empty when not given
  std::string history_entry;  ///< where the calibration it replaced was filed (empty: there was none)
  std::string error;          ///< why the write failed; empty when it did not
  std::string exported;       ///< the --export file beside it (empty: none asked for)
  std::string export_error;   ///< why writing `exported` failed; empty when it did not
};

void print_table(const RecalibrationResult& r, const std::optional<Eigen::Isometry3d>& truth,
                 const Written& written, const std::optional<ModelProvenance>& model) {
  std::ostringstream s;
  s << std::fixed;
  s << verdict_line(r) << '\n';
  if (r.accepted) {
    s << "  new T_world_camera (the camera's pose in the cell):\n" << pose_lines(r.T_world_camera, "    ");
  } else {
    s << "  next step: " << next_step(r.reason) << '\n';
  }
  s << "  mode " << to_string(r.mode) << ", coarse from " << to_string(r.coarse_source);
  if (r.coarse_source == CoarseSource::kKeypoints) {
    s << " (" << r.keypoint_detector << ", " << r.keypoint_inliers << " inliers)";
  }
  s << ", fine " << to_string(r.fine.status) << " after " << r.fine.iterations << " iterations\n";
  s << std::setprecision(2) << "  motion " << 1e3 * r.translation_change_m << " mm, " << std::setprecision(3)
    << r.rotation_change_deg << " deg\n";
  if (truth) {
    s << std::setprecision(3) << "  error against ground truth "
      << 1e3 * translation_distance_m(r.T_reference_current, *truth) << " mm, " << std::setprecision(4)
      << rad_to_deg(rotation_distance_rad(r.T_reference_current, *truth)) << " deg\n";
  }
  s << std::setprecision(1) << "  time " << r.timings.total_ms << " ms (prepare " << r.timings.prepare_ms
    << ", coarse " << r.timings.coarse_ms << ", mode " << r.timings.mode_ms << ", fine " << r.timings.fine_ms
    << ", verdict " << r.timings.verdict_ms << ")\n";
  if (model) s << "  reference model " << model->describe() << '\n';
  if (r.accepted && written.file.empty()) {
    s << "  not written: --out FILE stores it (atomically, the previous calibration kept in its history)\n";
  } else if (r.accepted && written.error.empty()) {
    s << "  written to " << written.file;
    if (!written.history_entry.empty()) s << " (the previous calibration is kept as " << written.history_entry << ")";
    s << '\n';
    if (!written.exported.empty() && written.export_error.empty()) {
      s << "  exported to " << written.exported << '\n';
    } else if (!written.exported.empty()) {
      s << "  NOT EXPORTED to " << written.exported << " (the error is on stderr): recal export " << written.file
        << " --format ... writes it from the calibration written\n";
    }
  } else if (r.accepted) {
    s << "  NOT WRITTEN to " << written.file << " (the error is on stderr): the pose above is the new calibration\n";
  }
  std::cout << s.str();
}

int run_recalibrate(const RecalibrateOptions& o) {
  if (!o.export_format.empty() && o.out.empty()) {
    throw Error("--export writes beside the calibration --out writes: give --out too", ErrorKind::kUsage);
  }
  PreparedReference reference = prepare_reference(o.pipeline);
  const RecordingReader current(o.current);
  check_same_camera(reference.model->calibration(), current.calibration(),
                    (current.directory() / "calibration.json").string());
  const int index = chosen_frame(current, o.frame, "--frame");
  const Frame frame = current.read_frame(index);

  const Recalibrator recalibrator(reference.model, recalibration_options(o.pipeline, reference.model->calibration()));
  const RecalibrationResult result = recalibrator.recalibrate(frame);
  if (!o.agreement_png.empty()) write_agreement_picture(o.agreement_png, recalibrator, frame, result);
  if (reference.saved) save_built_model(*reference.saved);  // the input was good: keep the model for next time
  const std::optional<ModelProvenance> provenance =
      reference.saved ? std::optional<ModelProvenance>(reference.saved->provenance) : std::nullopt;

  // The true motion when the recording has ground truth (simulated and public datasets): reported, never used.
  std::optional<Eigen::Isometry3d> truth;
  const auto current_truth = current.ground_truth();
  const auto reference_truth = reference.recording->ground_truth();
  if (current_truth && reference_truth && current_truth->find(index) &&
      reference_truth->find(reference.recording->frame_indices().front())) {
    truth = reference_truth->find(reference.recording->frame_indices().front())->T_world_camera.inverse() *
            current_truth->find(index)->T_world_camera;
  }

  // A write that fails comes after the verdict and the pose are printed: they are what a person needs to put the
  // calibration in place by hand.
  Written written;
  if (result.accepted && !o.out.empty()) {
    written.file = o.out;
    const Calibration updated = updated_calibration(reference.model->calibration(), result.T_world_camera,
                                                    recalibration_record(o.pipeline, o.current, frame));
    try {
      written.history_entry = CalibrationStore(o.out).commit(updated).string();
    } catch (const Error& e) {
      written.error = e.what();
    }
    if (written.error.empty() && !o.export_format.empty()) {
      const ExportFormat format = parse_export_format(o.export_format);
      written.exported = export_path(o.out, format).string();
      try {
        write_file_atomically(written.exported, export_calibration(updated, format, o.out));
      } catch (const Error& e) {
        written.export_error = e.what();
      }
    }
  }
  if (o.json) {
    nlohmann::json j = result_json(result);
    j["timings_ms"]["reference_model"] = reference.build_ms;
    if (provenance) j["reference_model"] = provenance_json(*provenance);
    j["current"] = {{"recording", o.current}, {"frame", index}};
    if (truth) {
      j["ground_truth"] = {{"T_reference_current", pose_to_json(*truth)},
                           {"translation_error_m", translation_distance_m(result.T_reference_current, *truth)},
                           {"rotation_error_deg", rad_to_deg(rotation_distance_rad(result.T_reference_current, *truth))}};
    }
    if (!written.file.empty() && written.error.empty()) j["written"] = written.file;
    if (!written.exported.empty() && written.export_error.empty()) j["exported"] = written.exported;
    if (!written.export_error.empty()) j["export_error"] = written.export_error;
    if (!written.error.empty()) j["write_error"] = written.error;
    print_json(j);
  } else {
    print_table(result, truth, written, provenance);
  }
  if (!written.error.empty() || !written.export_error.empty()) {
    std::cerr << written.error << written.export_error << '\n';
    return kExitWriteFailed;
  }
  return result.accepted ? kExitSuccess : kExitRejected;
}

}  // namespace

Command add_recalibrate_command(CLI::App& parent) {
  auto options = std::make_shared<RecalibrateOptions>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "recalibrate",
      "Re-estimate the camera's extrinsic (T_world_camera) from a current frame and the reference recording taken at\n"
      "calibration time. Prints the verdict; when accepted the new pose and the file it wrote, when rejected the\n"
      "next step.\n"
      "Exit codes: 0 accepted, 1 rejected (with the reason), 2 bad input or usage, 3 accepted but the calibration\n"
      "could not be written to --out (the verdict and the pose are printed first).");
  add_pipeline_options(*app, options->pipeline);
  app->add_option("--current", options->current, "Recording with the current frame")->required();
  add_frame_option(*app, "--frame", options->frame, "Frame index in the current recording (default: its first)");
  app->add_option("--out", options->out,
                  "Calibration file to update when accepted (atomic; the previous one is kept in "
                  "calibration_history/ beside it)");
  app->add_option("--export", options->export_format,
                  "Also write the new pose beside --out for a robotics stack, as `recal export` does: tf2-static "
                  "(CALIBRATION.launch.py), urdf (.urdf), easy-handeye (.easy_handeye.yaml) or json (.transform.json)")
      ->check(CLI::IsMember(export_format_names()));
  app->add_option("--agreement-png", options->agreement_png,
                  "Also write a picture of where the current frame agrees with the reference at the pose found "
                  "(green: the same surface; red: a near miss, as a wrong pose, a moved object or a person leave; "
                  "grey: not compared): what to look at after a disagreement");
  app->add_flag("--json", options->json, "Machine-readable output");
  command.app = app;
  command.run = [options] { return run_recalibrate(*options); };
  return command;
}

}  // namespace recal::cli
