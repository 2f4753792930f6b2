#pragma once
// `workcell`: the source study's Tables 3-6 (4.2) on the simulator's empty table pushed by hand, and recal's
// automatic pipeline on the same frames.
//
// The study moved its empty workbench by hand while the Kinect and the room stayed, and registered the whole frame
// after the move (source) onto the frame before it (target), both mapped into the world frame with the calibration
// (z = 0 at the table top), with PCL's ICP, GICP and NICP from the identity. It repeated this on hand-cut clouds:
// without people, without people and the floor (z < -20 cm), and with only the table top left. The simulator's
// scenarios full, no-people, no-floor and no-noise are those four cases (the push: 8 cm along the bench, 4 cm
// across, 4 deg; people at the bench in both frames; the cuts applied to the depth images).
//
// Per case: ICP, GICP and NICP with the study's phase-2 parameters (study_workcell_settings: 0.5 m gate, stop on
// 1e-7 m^2, 0.1 deg or 100 iterations), and NDT (not in the study; 40/20/10 cm cells), on the clouds, reporting
// the study's MSE (eq. (32) over the source points with a target point within the 0.5 m gate), the true error of the camera pose it implies (the
// registration in the world frame turned into T_reference_current) and the registration's time. Then recal's
// Recalibrator on the same frames (mode auto, keypoints, one thread), which on the full cloud is the study's
// question without the hand cutting. A fifth case, not in the study, pushes the filled bench the same way.
//
// Outputs (in <out>/workcell/): workcell.csv (one row per case and method), workcell.png (MSE, errors and time
// per case), summary.md with the study's numbers beside recal's. The dense methods see every valid pixel, as in the
// study; `quick` keeps every 8th pixel in each direction and runs the full, no-floor and filled-bench cases.

#include <filesystem>
#include <string>
#include <vector>

#include "recal/lab/experiment.hpp"
#include "recal/lab/methods.hpp"

namespace recal::experiments {

/// One row of the study's Tables 3-6 (or recal's extra case), with what the study measured.
struct WorkcellCase {
  std::string scenario;  ///< simulator scenario name (full, no-people, no-floor, no-noise, bench-shift)
  std::string scene;     ///< built-in cell
  std::string title;     ///< e.g. "full cloud (Table 3)"
  bool in_study = true;
  double study_mse_icp = 0, study_mse_gicp = 0, study_mse_nicp = 0;  ///< [m^2] (the study writes "m")
  double study_ms_icp = 0, study_ms_gicp = 0, study_ms_nicp = 0;     ///< [ms]
};

/// The study's four cases (Tables 3-6) and the filled bench pushed the same way; quick: full, no-floor and the
/// filled bench.
std::vector<WorkcellCase> workcell_cases(bool quick);

/// ICP, GICP and NICP with the study's phase-2 parameters, in the study's table order, then NDT.
std::vector<MethodSpec> workcell_methods();

/// Within 1 cm and 1 deg of the true camera pose (the study judged "a few millimetres" by eye).
CorrectnessThresholds workcell_correctness();

/// The experiment (see the file comment); registered as "workcell".
ExperimentOutput run_workcell(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
