#pragma once
// `suite`: the main job's targets on a seeded suite of simulated scenarios, each run through the Recalibrator as a
// user runs it (reference model from the reference recording, one recalibration of the current frame, auto mode,
// IR keypoints, one thread per scenario).
//
// Scenarios (suite_scenarios(); a pure function of the seed and the index):
//   camera-bump  60 %: the camera moved by up to 20 cm and 10 deg (uniform in both, random directions)
//   bench-shift  20 %: the bench pushed along the floor by up to 20 cm and turned by up to 10 deg about the vertical
//   large        20 %: the camera moved by 20-50 cm and 10-45 deg, the range recal claims at its edge
// each on the filled bench (canonical layout or a seeded jitter of it), the cluttered bench or the empty table,
// with people at the bench in neither, the current or both recordings, and the current recording's depth noise
// scaled by 1, 1.5, 2 or 3; for half of the noisier scenarios the calibration states the scaled noise model (its
// depth_noise coefficients times the scale: a user who measured the sensor), for the other half it keeps the
// default model (a sensor noisier than its calibration says).
//
// Judgement: success = accepted and within 5 mm and 0.25 deg of the true T_reference_current. Accepted and
// outside that is "accepted and wrong", the failure a user cannot see: every such case is listed in the summary
// with its seed and motion. Rejections are counted by reason (a rejection is safe: the user keeps the old
// calibration and is told why).
//
// Outputs (in <out>/suite/): suite.csv (one row per scenario: its parameters, the verdict, the errors, the time of
// every stage), suite_errors.png (error against the true motion, accepted right / accepted wrong / rejected),
// suite_time.png (sorted time per stage), summary.md. `quick`: 10 scenarios.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "recal/lab/experiment.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

/// One scenario of the suite.
struct SuiteScenario {
  std::size_t index = 0;
  std::string kind;               ///< camera-bump, bench-shift, large
  std::string scene;              ///< built-in cell
  std::uint64_t scene_seed = 0;   ///< layout jitter (0: canonical)
  sim::ScenarioSpec spec;         ///< what run_scenario renders (its seed drives noise and people)
  bool noise_in_calibration = false;  ///< the calibration's depth_noise is scaled by spec.noise_scale_current
};

/// The suite's scenarios for `seed`: 500 (quick: 10).
std::vector<SuiteScenario> suite_scenarios(std::uint64_t seed, bool quick);

/// Success: accepted within these of the truth.
inline constexpr double kSuiteMaxTranslationErrorM = 0.005;
inline constexpr double kSuiteMaxRotationErrorDeg = 0.25;

/// The experiment (see the file comment); registered as "suite".
ExperimentOutput run_suite(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
