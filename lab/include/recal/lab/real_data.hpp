#pragma once
// `real`: registrations of real scans against their ground truth.
//
// The Stanford bunny scans bun0 -> bun4 of PCL's test data (two views about 45 degrees apart, partial overlap;
// ground truth from PCL's registration tests, see ../shared/data/pcl_bunny/SOURCE.md): every method from the
// identity (no guess) with the study's phase-1 parameters, the same methods started from the global pose (what the
// fine stage alone gains) and global+fine.
//
// RGB-D frame pairs with ground-truth camera poses (TUM fr1/xyz, 7-Scenes) through recal's pipeline: every current
// frame recalibrated against a reference frame, the verdict and the pose error (src/experiments/rgbd_pairs.hpp
// states the selection). `quick` recalibrates 3 of the 24 7-Scenes pairs.
//
// Outputs (in <out>/real/): real.csv (bunny: one row per start and method), real_trace.csv (every iteration),
// pcl_bunny_bun0_bun4.png (MSE and true error against the iteration), real_pipeline.csv (one row per RGB-D pair and
// pipeline variant), pipeline_7scenes.png (error against the current frame), summary.md.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// T_bun4_bun0 as stated by PCL's test suite (test_registration.cpp, bun0_to_bun4_groundtruth).
Eigen::Isometry3d bun0_to_bun4_ground_truth();

/// The experiment (see the file comment); registered as "real".
ExperimentOutput run_real(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
