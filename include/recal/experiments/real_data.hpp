#pragma once
// `real`: registrations of real scans against their ground truth, for every method and recal's global+fine.
//
// Now: the Stanford bunny scans bun0 -> bun4 of PCL's test data (two views about 45 degrees apart, partial overlap;
// ground truth from PCL's registration tests, see ../shared/data/pcl_bunny/SOURCE.md), every method from the
// identity (no guess) with the study's phase-1 parameters and global+fine, and the same methods started from the
// global pose (how much the fine stage alone gains).
//
// `quick` changes nothing yet (one pair of small scans); it will select fewer frame pairs of the RGB-D datasets.
//
// Outputs (in <out>/real/): real.csv (one row per pair, start and method), real_trace.csv (every iteration),
// one PNG per pair (MSE and true error against the iteration), summary.md.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "recal/experiments/experiment.hpp"

namespace recal::experiments {

/// T_bun4_bun0 as stated by PCL's test suite (test_registration.cpp, bun0_to_bun4_groundtruth).
Eigen::Isometry3d bun0_to_bun4_ground_truth();

/// The experiment (see the file comment); registered as "real".
ExperimentOutput run_real(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
