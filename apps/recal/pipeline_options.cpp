#include "pipeline_options.hpp"

#include <chrono>
#include <opencv2/core/utility.hpp>
#include <sstream>

#include "cell_checks.hpp"
#include "recal/core/error.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/initial_guess.hpp"
#include "recal/pipeline/reference_model_file.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "text_format.hpp"

namespace recal::cli {

namespace {

// A default as --help shows it: 1, 0.05.
std::string number_text(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

Eigen::Vector3d parse_gravity(const std::string& text) {
  const Eigen::Vector3d g = vector_from_text(text, "--gravity", "ax,ay,az");
  if (g.norm() == 0) throw Error("--gravity must not be all zero (got '" + text + "')", ErrorKind::kUsage);
  return g;
}

}  // namespace

void add_pipeline_options(CLI::App& app, PipelineOptions& o) {
  app.add_option("--reference", o.reference, "Recording taken at calibration time")->required();
  app.add_option("--calibration", o.calibration,
                 "Calibration to recalibrate (default: the reference recording's calibration.json). Every "
                 "recalibration composes from the pose the reference was captured at, which this file and the "
                 "reference must agree on");
  app.add_flag("--reference-recaptured", o.reference_recaptured,
               "State that the reference frames were captured at the calibration's T_world_camera (after the "
               "reference recording was replaced): the calibration's anchor moves to them");
  app.add_option("--reference-frames", o.reference_frames,
                 "Reference frames to combine (per-pixel median; drops people who walked through)")
      ->check(CLI::Range(1, 100));
  app.add_option("--init", o.init,
                 "Initial guess: JSON with T_reference_current (4x4 row-major), a bare JSON 4x4 or 16 numbers; skips "
                 "keypoints");
  app.add_option("--gravity", o.gravity,
                 "Gravity measured by an accelerometer in the current camera frame, pointing down (ax,ay,az): "
                 "fixes roll and pitch of the initial guess when keypoints fail");
  app.add_option("--mode", o.mode, "What moved")->check(CLI::IsMember(motion_mode_names()))->capture_default_str();
  app.add_option("--method", o.method, "Dense registration method")
      ->check(CLI::IsMember(registration_method_names()))
      ->capture_default_str();
  app.add_option("--detector", o.detector,
                 "IR keypoint detector of the coarse stage, e.g. orb, surf, akaze:max=800 (default: the calibration's "
                 "keypoint_detector, else fast+brief); ORB follows as the fallback when it gives no estimate");
  app.add_flag("--no-keypoints", o.no_keypoints, "Skip the keypoint stage (small motions, or --gravity)");
  const PoseTolerance tolerance;
  app.add_option("--tolerance-mm", o.tolerance_mm,
                 "Accuracy the cell needs: the 95 % bound of the workspace's displacement must be within it [mm] "
                 "(default: the calibration's tolerance, else " + number_text(1e3 * tolerance.translation_m) + ")")
      ->check(CLI::PositiveNumber);
  app.add_option("--tolerance-deg", o.tolerance_deg,
                 "Accuracy the cell needs in rotation [deg] (default: the calibration's tolerance, else " +
                     number_text(tolerance.rotation_deg) + ")")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", o.threads, "Threads")->check(CLI::Range(1, 256));
  app.add_flag("--no-saved-model", o.no_saved_model,
               "Build the reference model from the reference frames without reading or writing its saved copy "
               "(CALIBRATION.refmodel beside the calibration, rebuilt by itself whenever the reference, the "
               "calibration or the options change)");
}

ReferenceOptions reference_options(const PipelineOptions& o, const Calibration& used) {
  ReferenceOptions options;
  options.num_threads = o.threads;
  options.prepare_keypoints = !o.no_keypoints && o.init.empty();
  const std::string detector = !o.detector.empty() ? o.detector : used.keypoint_detector.value_or("");
  if (!detector.empty()) options.keypoints.features = parse_feature_config(detector);
  options.detector_from_calibration = o.detector.empty();
  return options;
}

PreparedReference prepare_reference(const PipelineOptions& o) {
  PreparedReference prepared;
  prepared.recording = std::make_unique<RecordingReader>(o.reference);
  std::optional<GivenCalibration> calibration;
  if (!o.calibration.empty()) calibration = GivenCalibration{read_calibration(o.calibration), o.calibration};
  const Calibration& used = calibration ? calibration->calibration : prepared.recording->calibration();
  // Checked here, not in the Recalibrator, so that the message names the file to fix.
  const std::string used_file =
      calibration ? o.calibration : (prepared.recording->directory() / "calibration.json").string();
  if (o.mode == "bench-moved" && !used.workspace_world) {
    throw Error(used_file, "--mode bench-moved needs the workspace box of the bench (workspace_world)");
  }
  // --threads bounds OpenCV's own pool too (the tone map's CLAHE, blurs), not only recal's threads.
  cv::setNumThreads(o.threads);
  const ReferenceOptions options = reference_options(o, used);
  const auto start = std::chrono::steady_clock::now();
  const ReferenceCapture capture = o.reference_recaptured ? ReferenceCapture::kRecaptured : ReferenceCapture::kRecorded;
  if (o.no_saved_model) {
    prepared.model = load_reference_model(*prepared.recording, calibration, options, o.reference_frames, capture);
  } else {
    ReferenceModelLoad load = load_or_build_reference_model(*prepared.recording, calibration, options,
                                                            saved_model_path(used_file), o.reference_frames, capture,
                                                            SaveBuilt::kLater);
    prepared.model = load.model;
    prepared.saved = std::move(load);
  }
  prepared.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (o.mode == "bench-moved") {
    // Only the workspace drives a bench-moved registration: a box that misses the bench leaves it nothing to work
    // with, which would show much later as coarse_failed or too_few_correspondences.
    const Calibration& anchored = prepared.model->calibration();
    const Frame first = prepared.recording->read_frame(prepared.recording->frame_indices().front());
    check_workspace_share(workspace_share(first, anchored, anchored.T_world_camera, *anchored.workspace_world),
                          used_file, o.reference);
  }
  return prepared;
}

nlohmann::json provenance_json(const ModelProvenance& provenance) {
  nlohmann::json j = {{"source", provenance.loaded ? "loaded" : "built"},
                      {"file", provenance.file.string()},
                      {"ms", provenance.ms}};
  if (!provenance.rebuilt_because.empty()) j["rebuilt_because"] = provenance.rebuilt_because;
  if (!provenance.save_error.empty()) j["save_error"] = provenance.save_error;
  return j;
}

RecalibrationOptions recalibration_options(const PipelineOptions& o, const Calibration& calibration) {
  RecalibrationOptions options;
  if (o.tolerance_mm || o.tolerance_deg) {
    PoseTolerance tolerance = calibration.tolerance.value_or(PoseTolerance{});
    if (o.tolerance_mm) tolerance.translation_m = 1e-3 * *o.tolerance_mm;
    if (o.tolerance_deg) tolerance.rotation_deg = *o.tolerance_deg;
    options.verdict.tolerance = tolerance;
  }
  options.mode = parse_motion_mode(o.mode);
  options.method = parse_registration_method(o.method);
  options.use_keypoints = !o.no_keypoints;
  options.num_threads = o.threads;
  if (!o.init.empty()) options.initial_T_reference_current = read_initial_guess(o.init, "T_reference_current");
  if (!o.gravity.empty()) options.gravity_current = parse_gravity(o.gravity);
  return options;
}

RecalibrationRecord recalibration_record(const PipelineOptions& options, const std::string& current_recording,
                                         const Frame& frame) {
  RecalibrationRecord record;
  record.reference_recording = options.reference;
  record.current_recording = current_recording;
  record.current_frame = frame.index;
  record.current_frame_checksum = frame_checksum(frame);
  record.reference_recaptured = options.reference_recaptured;
  return record;
}

}  // namespace recal::cli
