#pragma once
// The flags recalibrate and monitor share: where the reference is and how the pipeline runs.

#include <memory>
#include <optional>
#include <string>

#include "cli.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/recalibrator.hpp"

namespace recal::cli {

struct PipelineOptions {
  std::string reference;
  std::string calibration;  ///< empty: the reference recording's calibration.json
  std::size_t reference_frames = 5;
  std::string init;         ///< JSON file with T_reference_current
  std::string gravity;      ///< "ax,ay,az"
  std::string mode = "auto";
  std::string method = "nicp";
  std::string detector;     ///< empty: the calibration's keypoint_detector, else fast+brief (then orb)
  bool no_keypoints = false;
  bool reference_recaptured = false;  ///< the reference frames were captured at the calibration's T_world_camera
  std::optional<double> tolerance_mm;   ///< unset: the calibration's tolerance, else 1 mm
  std::optional<double> tolerance_deg;  ///< unset: the calibration's tolerance, else 0.05 deg
  int threads = 1;
};

void add_pipeline_options(CLI::App& app, PipelineOptions& options);

struct PreparedReference {
  std::unique_ptr<RecordingReader> recording;
  std::shared_ptr<const ReferenceModel> model;
  double build_ms = 0;  ///< building the model (once per calibration, not part of a recalibration)
};

/// Opens the reference recording and builds its model. Throws recal::Error for bad input.
PreparedReference prepare_reference(const PipelineOptions& options);
/// The recalibration settings the flags describe, for a reference with `calibration` (its tolerance where the
/// flags give none). Throws recal::Error for bad flags.
RecalibrationOptions recalibration_options(const PipelineOptions& options, const Calibration& calibration);
/// What a calibration written after recalibrating `frame` of `current_recording` records about its origin.
RecalibrationRecord recalibration_record(const PipelineOptions& options, const std::string& current_recording,
                                         const Frame& frame);

}  // namespace recal::cli
