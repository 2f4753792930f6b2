#pragma once
// `keypoints`: the source study's Tables 7-10 (4.3) on the simulator's filled bench, for every detector recal
// offers, with the study's keypoint ICP and with recal's matched-RANSAC KeypointRegistration, and the study's
// headline comparison of keypoint registration against dense registration time.
//
// The study moved the Kinect in front of a filled bench (x 5/10/15/20 cm; small/medium/large rotations; x 5-20 cm
// with y 10 cm; z 11 cm), found SURF keypoints in the IR image, lifted them with a 3x3 median of the depth and ran
// ICP on the two keypoint clouds from the identity (0.5 m gate; stop on 1e-8 m^2, 0.1 deg or 100 iterations). The
// simulator's keypoints-x, keypoints-rotation, keypoints-xy and keypoints-z scenarios are those cases.
//
// Per case and detector (detector_names()): the keypoints of both frames (KeypointRegistration::prepare), then
//   study-icp   study_keypoint_icp (recal/lab/study_keypoint_icp.hpp): ICP on the lifted keypoint clouds;
//   recal       KeypointRegistration::estimate: descriptor matches, RANSAC, least squares on the inliers;
// each with the study's MSE (eq. (32) over the current frame's keypoints, target keypoints within 0.5 m), the true
// camera pose error, the registration time (the keypoints of the current frame not included, as in the study's
// table; their detection time is a column of its own) and the keypoint counts. Per case also dense ICP with the
// study's keypoint-phase parameters on the whole frame in the world frame (every 2nd pixel in each direction),
// the study's point of comparison (2236 ms against 21 ms).
//
// Outputs (in <out>/keypoints/): keypoints.csv (one row per case, detector and method), keypoints_dense.csv (one row
// per case), keypoints_error.png (true error per case, one series per detector and method), keypoints_time.png
// (registration time per detector against dense ICP), summary.md. `quick`: two cases (x 10 cm, rotation medium),
// three detectors (orb, surf, fast), dense ICP on every 8th pixel.

#include <filesystem>
#include <string>
#include <vector>

#include "recal/lab/experiment.hpp"
#include "recal/lab/methods.hpp"

namespace recal::experiments {

/// One row of the study's Tables 7-10 with what the study measured.
struct KeypointCase {
  std::string scenario;  ///< keypoints-x, keypoints-rotation, keypoints-xy, keypoints-z
  std::string variant;   ///< "5", "medium", ...
  std::string title;     ///< e.g. "x 5 cm (Table 7)"
  double study_mse_m2 = 0;
  double study_ms = 0;
  int study_keypoints = 0;
  bool study_correct = true;  ///< by eye
};

/// The study's twelve cases in its table order; quick: x 10 cm and rotation medium.
std::vector<KeypointCase> keypoint_cases(bool quick);

/// Every detector of detector_names(); quick: orb, surf, fast.
std::vector<std::string> keypoint_detectors(bool quick);

/// Within 1 cm and 1 deg of the true camera pose.
CorrectnessThresholds keypoint_correctness();

/// The experiment (see the file comment); registered as "keypoints".
ExperimentOutput run_keypoints(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
