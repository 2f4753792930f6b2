#pragma once
// `bunny-sweep`: the source study's Table 2 (4.1) on the 397-point Stanford bunny of PCL's test data
// (pcl_bunny/bunny.pcd), with recal's methods and the true pose error beside the study's MSE.
//
// As in the study, each case registers the bunny (source) onto a copy of itself moved by a known motion T (target),
// so the true T_target_source is T and the MSE (eq. (32)) is over the bunny's points. Motions are
// p' = R p + t with the rotation about the bunny file's origin (the study applied PCL transforms to the cloud as
// stored). The study does not state its rotation axis: recal sweeps about z, the axis of PCL's transform tutorials
// the study followed, and repeats every rotation test about y (the bunny's vertical axis, close to its centroid) as
// a robustness check.
//
// Methods: ICP, NICP, GICP, NDT with the study's phase-1 parameters (study_parameters.hpp), and recal's global+fine
// pipeline (FPFH + RANSAC, then the registration loop). NICP and GICP use k-NN PCA normals (k = 20) computed once
// on the bunny and moved with it.
//
// Outputs (in <out>/bunny-sweep/): bunny_sweep.csv (one row per case and method), one PNG per test and axis
// (log10 MSE, translation error and rotation error against the sweep: the study's figures 35-41 plus the truth),
// summary.md.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "recal/lab/experiment.hpp"
#include "recal/lab/methods.hpp"

namespace recal::experiments {

enum class SweepKind {
  kTranslation,  ///< the value is the translation along each listed axis [m]
  kRotation,     ///< the value is the rotation angle [deg], with a fixed translation
};

/// One row of the study's Table 2.
struct SweepTest {
  int number = 0;  ///< 1-7
  SweepKind kind = SweepKind::kTranslation;
  /// Translation tests: translation = value x direction, with direction (1,0,0), (1,1,0) or (1,1,1).
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  /// Rotation tests: the translation applied with every rotation [m].
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  std::string name;  ///< e.g. "translation x+y", "rotation + 0.5 m x"
  /// What the study reported for ICP, NICP and GICP (from its text on figures 35-41), for the summary.
  std::string study_icp, study_nicp, study_gicp;
};

/// Table 2 of the study, tests 1-7.
std::vector<SweepTest> bunny_sweep_tests();

/// The swept values: translations 0-4 m in 0.05 m steps, rotations 0-90 deg in 1 deg steps; quick: 5 of each
/// (0, a small, a medium and a large value, and the end).
std::vector<double> bunny_sweep_values(SweepKind kind, bool quick);

/// Rotation axes of the rotation tests: the primary one (z) first, then the robustness check (y).
std::vector<Eigen::Vector3d> bunny_sweep_rotation_axes();

/// The motion T (target = T x source) of `test` at `value` (m or deg), rotating about `rotation_axis`.
Eigen::Isometry3d bunny_sweep_motion(const SweepTest& test, double value, const Eigen::Vector3d& rotation_axis);

/// ICP, NICP, GICP, NDT (study parameters) and global+fine.
std::vector<MethodSpec> bunny_sweep_methods();

/// A registration counts as correct within 1 cm and 1 deg of the applied motion.
CorrectnessThresholds bunny_correctness();

/// The experiment (see the file comment); registered as "bunny-sweep".
ExperimentOutput run_bunny_sweep(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
