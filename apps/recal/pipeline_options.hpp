#pragma once
// The flags recalibrate and monitor share: where the reference is and how the pipeline runs.

#include <memory>
#include <optional>
#include <string>

#include "cli.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_recording.hpp"

namespace recal::cli {

/// Defaults: those of a default-constructed RecalibrationOptions and ReferenceOptions (tests/cli/cli_defaults_test).
struct PipelineOptions {
  std::string reference;
  std::string calibration;  ///< empty: the reference recording's calibration.json
  std::size_t reference_frames = kDefaultReferenceFrames;
  std::string init;         ///< read_initial_guess(): JSON with T_reference_current, a bare 4x4 or 16 numbers
  std::string gravity;      ///< "ax,ay,az"
  std::string mode = to_string(RecalibrationOptions{}.mode);
  std::string method = to_string(RecalibrationOptions{}.method);
  std::string detector;     ///< empty: the calibration's keypoint_detector, else fast+brief (then orb)
  bool no_keypoints = false;
  bool reference_recaptured = false;  ///< the reference frames were captured at the calibration's T_world_camera
  std::optional<double> tolerance_mm;   ///< unset: the calibration's tolerance, else 1 mm
  std::optional<double> tolerance_deg;  ///< unset: the calibration's tolerance, else 0.05 deg
  int threads = RecalibrationOptions{}.num_threads;
  bool no_saved_model = false;  ///< build the reference model without reading or writing its saved copy
};

void add_pipeline_options(CLI::App& app, PipelineOptions& options);

struct PreparedReference {
  std::unique_ptr<RecordingReader> recording;
  std::shared_ptr<const ReferenceModel> model;
  double build_ms = 0;  ///< reading or building the model (not part of a recalibration)
  /// Where the model came from, and its key until saved (save_built_model once the command's input is checked:
  /// a command that fails for bad input leaves no file behind). Unset with --no-saved-model.
  std::optional<ReferenceModelLoad> saved;
};

/// The reference model's settings the flags describe for a reference with calibration `used`.
ReferenceOptions reference_options(const PipelineOptions& options, const Calibration& used);
/// Opens the reference recording and builds its model. Throws recal::Error for bad input.
PreparedReference prepare_reference(const PipelineOptions& options);
/// The provenance as recalibrate --json reports it: {"source": "loaded"|"built", "file", "ms", "rebuilt_because",
/// "save_error"} (the last two when set).
nlohmann::json provenance_json(const ModelProvenance& provenance);
/// The recalibration settings the flags describe, for a reference with `calibration` (its tolerance where the
/// flags give none). Throws recal::Error for bad flags.
RecalibrationOptions recalibration_options(const PipelineOptions& options, const Calibration& calibration);
/// What a calibration written after recalibrating `frame` of `current_recording` records about its origin.
RecalibrationRecord recalibration_record(const PipelineOptions& options, const std::string& current_recording,
                                         const Frame& frame);

}  // namespace recal::cli
