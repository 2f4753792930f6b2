#pragma once
// Robust pose from putative 3D-3D correspondences (keypoint matches, FPFH matches, flow tracks): RANSAC with the
// 3-point Umeyama solver (Fischler & Bolles 1981), edge-length consistency pre-check on each sample (a rigid motion
// preserves distances), then least squares on the inliers. Deterministic for a seed.
//
// The loop (see ransac.cpp for the equations):
//  1. draw 3 distinct correspondences (std::mt19937_64 with an unbiased bounded draw, so the sequence is the same on
//     every platform and standard library);
//  2. skip the sample unless its three edges have the same length in source and target (within
//     edge_length_tolerance x inlier_threshold_m) and its points are spread (min_sample_spread_m) in both clouds;
//  3. solve the pose of the 3 pairs in closed form (Umeyama 1991) and score it with the truncated quadratic
//     sum_i min(|T s_i - t_i|^2, threshold^2) (MSAC, Torr & Zisserman 2000): inliers (|T s - t| < threshold) count
//     by their residual, outliers by the threshold, so among poses with as many inliers the tighter one wins;
//  4. on a new best hypothesis, re-estimate by least squares on all its inliers and re-collect the inliers with the
//     refined pose, up to refinement_rounds times while the score improves (local optimisation, Chum, Matas &
//     Kittler 2003, LO-RANSAC);
//  5. stop when max_iterations draws were made or when, at the best inlier ratio w seen so far, the probability of
//     never having drawn an all-inlier sample drops below 1 - confidence: N = log(1 - p) / log(1 - w^3);
//  6. optionally (max_false_alarms > 0) accept the best consensus only when chance would not explain it: the
//     expected number of equally large consensus sets among unrelated pairs, over all hypotheses tried (a-contrario
//     number of false alarms, after Moisan & Stival 2004), must stay below max_false_alarms. Dense clutter lets a
//     few random matches agree on some pose; a minimum inlier count alone cannot tell that from a real match.
//
// Thread-safety: a pure function of its arguments; concurrent calls are safe.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace recal {

struct RansacOptions {
  double inlier_threshold_m = 0.01;  ///< |T s - t| below this is an inlier [m]
  /// Reject a sample unless every pair of its edges agrees: |(|s_i - s_j| - |t_i - t_j|)| <= this factor x
  /// inlier_threshold_m.
  double edge_length_tolerance = 2.0;
  /// Samples whose points lie closer together than this are skipped [m]: in source and in target, each point of a
  /// sample must lie at least this far from the line through the other two (so also from each of them). A nearly
  /// collinear sample leaves the rotation about its line undetermined.
  double min_sample_spread_m = 0.01;
  int max_iterations = 10000;         ///< samples drawn at most (skipped ones included)
  double confidence = 0.999;          ///< stop early once this probability of having seen an all-inlier sample
  int min_inliers = 6;                ///< fewer agreeing correspondences: success = false (at least 3)
  std::uint64_t seed = 1;
  /// Least-squares re-estimation rounds on the inliers of each new best hypothesis (at least 1): solve on the
  /// inliers, re-collect the inliers with the refined pose, repeat while the score improves.
  int refinement_rounds = 2;
  /// Significance check (step 6): success needs NFA <= this. 0 disables it (only min_inliers decides). Real
  /// consensus sets score NFA < 1e-20 where random ones score 1e-3 or more, so 1e-6 is a safe choice.
  double max_false_alarms = 0;
};

struct RansacResult {
  bool success = false;                     ///< false: fewer than min_inliers agree on the best pose
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  std::vector<std::uint32_t> inliers;       ///< indices into the correspondence arrays, ascending
  int iterations = 0;                       ///< samples drawn
  double inlier_rmse_m = 0;                 ///< RMS of |T s - t| over the inliers [m]
  int hypotheses = 0;                       ///< samples that passed the pre-checks and were scored
  /// Significance check only (max_false_alarms > 0): inliers the best pose would collect from unrelated pairs, and
  /// log10 of the number of false alarms (more negative = more significant).
  double chance_inliers = 0;
  double log10_false_alarms = 0;
};

/// source[i] corresponds to target[i]. Throws recal::Error (kUsage) when the arrays differ in length or an option
/// is out of range; too few or inconsistent correspondences are success = false, never an exception. Points must be
/// finite (a non-finite pair is never an inlier).
RansacResult ransac_pose(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                         const RansacOptions& options = {});

}  // namespace recal
