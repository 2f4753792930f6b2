#pragma once
// `select-detector`: the study's second proposed next step - choose the IR keypoint detector for a work cell from
// the cell itself, and store the choice in its calibration.
//
// Input: a reference recording (ExperimentOptions::reference: its first frame and calibration.json), or, without
// one, the simulator's filled bench. Perturbations with a known answer: seeded camera motions of 2-15 cm and 1-8 deg
// in random directions with the depth noise scaled by 1 or 2,
//   - built-in cell: rendered by the simulator (the current recording of a camera-bump scenario);
//   - recording: its own frame reprojected into the moved camera (reproject_frame: every valid pixel's 3D point
//     forward-projected with a depth buffer, IR carried along, one-pixel cracks filled, axial noise from the
//     calibration's depth_noise model added), which sees only what the reference saw (no disocclusion content).
// For every detector of detector_names(): KeypointRegistration (descriptor matches + RANSAC) of each perturbed frame
// against the reference; success = a pose within 1 cm and 1 deg of the truth. Ranking: most successes, then within
// the coarse stage's time budget (kDetectorTimeBudgetMs: a detector far slower buys accuracy the dense stage
// gives anyway), then the smaller median translation error, then the shorter median time.
//
// Outputs (in <out>/select-detector/): select_detector.csv (one row per perturbation and detector),
// select_detector_ranking.csv, select_detector.png (error per perturbation, one series per detector),
// calibration.json (the reference calibration with keypoint_detector set to the winner: copy it over the
// recording's calibration.json and `recal recalibrate` uses it), summary.md. `quick`: 3 perturbations, 3 detectors.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// `frame` as a camera moved by T_reference_current (current camera -> reference camera) would see it: depth and IR
/// forward-projected with a depth buffer, isolated holes filled from their nearest-depth neighbour, then zero-mean
/// Gaussian depth noise of noise_scale x calibration.depth_noise (seeded; 0: none). Pixels nothing projects to are
/// invalid (depth 0). Throws recal::Error (kBadInput) when the frame's size disagrees with the calibration.
Frame reproject_frame(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_reference_current,
                      double noise_scale, std::uint64_t seed);

/// One detector's record over the perturbations.
struct DetectorScore {
  std::string detector;
  int trials = 0;
  int successes = 0;
  double median_translation_error_m = 0;  ///< over the trials that gave a pose (NaN when none did)
  double median_rotation_error_deg = 0;
  double median_time_ms = 0;  ///< CPU time of one estimate (keypoints of the perturbed frame included)
  double median_inliers = 0;
};

/// Median time of one keypoint estimate [ms, one thread] within which a detector counts as affordable for the
/// coarse stage of a recalibration.
inline constexpr double kDetectorTimeBudgetMs = 25.0;

/// Sorted best first: more successes, then median time within `time_budget_ms`, then smaller median translation
/// error (NaN last), then less time.
std::vector<DetectorScore> rank_detectors(std::vector<DetectorScore> scores,
                                          double time_budget_ms = kDetectorTimeBudgetMs);

/// The experiment (see the file comment); registered as "select-detector".
ExperimentOutput run_select_detector(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
