#pragma once
// The RGB-D part of `real`: frame pairs of real datasets with ground-truth camera poses, each current frame
// recalibrated against a reference frame by recal's pipeline (Recalibrator, camera-moved: the room is static and
// the camera moved), the result judged against the truth T_reference_current = T_world_reference^-1 T_world_current.
//
// Selection (fixed, stated in the summary):
//   TUM fr1/xyz (tum_fr1_xyz_dvo_pairs): case_1, prev -> curr. case_2 is left out: its current depth image is
//     case_1's (SOURCE.md), so its pose and depth disagree.
//   7-Scenes (7scenes_tsdf_fusion_sample, frames 150-174): frame 150 as the reference, every later frame as the
//     current one (24 pairs, 0.8-16 deg and 2-102 mm apart); quick: frames 151, 162 and 174.

#include <filesystem>
#include <string>
#include <vector>

#include "case_runner.hpp"
#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// What the RGB-D section adds to `real`'s outputs.
struct RgbdSection {
  std::string markdown;                      ///< the section of summary.md
  std::vector<std::filesystem::path> files;  ///< CSV and plots written
  std::size_t cases = 0;                     ///< recalibrations run
};

/// Recalibrations the section will run (for the progress total).
std::size_t rgbd_case_count(bool quick);

/// Imports the datasets into a temporary directory (removed afterwards), runs the pipeline on every pair and
/// writes real_pipeline.csv and one plot per dataset with more than one pair into `directory`. Throws recal::Error
/// (kBadInput) naming the folder when a dataset is missing.
RgbdSection run_rgbd_pairs(const ExperimentOptions& options, const std::filesystem::path& directory,
                           ProgressTracker& progress);

}  // namespace recal::experiments
