#pragma once
// The six convergence criteria of the source study (sec. 2.5.1.1, step 5), combinable: the loop stops at the first
// iteration where any enabled criterion holds and reports which one it was.
//
// MSE is the study's eq. (32): the mean squared distance between the transformed source points and their partners,
// over the source points that found a partner (after the associator's distance gate, before rejectors).
// Transformation differences are measured at the centroid of the data: translation = how far the source centroid
// moved [m], rotation = the angle of the relative rotation [deg].

#include <optional>
#include <string>

#include "recal/core/pose.hpp"

namespace recal {

/// What ended a registration run.
enum class StopCriterion {
  kNone,                     ///< not stopped yet / nothing ran
  kAbsoluteMse,              ///< MSE <= absolute_mse_m2
  kMaxIterations,            ///< iteration budget spent
  kAbsoluteTransformation,   ///< the estimate left the bound around the initial guess (divergence guard)
  kRelativeTransformation,   ///< the update between two iterations fell below both epsilons
  kMaxSimilarIterations,     ///< MSE stopped improving for that many iterations in a row (oscillation)
  kRelativeMse,              ///< |MSE_k - MSE_k-1| <= relative_mse x MSE_k-1
  kTooFewCorrespondences,    ///< fewer pairs than the method needs
  kSolverFailure,            ///< the linear system had no finite solution
};

std::string to_string(StopCriterion criterion);

struct ConvergenceCriteria {
  /// Absolute MSE: converged once MSE <= this [m^2].
  std::optional<double> absolute_mse_m2;
  /// Maximum iterations (per level of a coarse-to-fine schedule). Always active.
  int max_iterations = 50;
  /// Absolute transformation threshold (divergence guard): stop as diverged once the estimate is farther than
  /// this from the initial guess [m] ...
  std::optional<double> max_translation_from_initial_m;
  /// ... or rotated more than this from it [deg].
  std::optional<double> max_rotation_from_initial_deg;
  /// Relative transformation: converged once one update moves the data less than translation_epsilon_m AND
  /// rotates it less than rotation_epsilon_deg. The study (PCL) used a squared translation of 1e-7 m^2
  /// (= 3.2e-4 m) with 0.5 deg (bunny) or 0.1 deg (work cell).
  std::optional<double> translation_epsilon_m = 1e-5;
  std::optional<double> rotation_epsilon_deg = 1e-3;
  /// ... and, when set, the update is small against the estimate's own uncertainty in every direction: its
  /// Mahalanobis length under the covariance of that iteration, sqrt(xi^T H xi / sigma^2) for the least-squares
  /// models (H of the iteration, sigma^2 = 2 cost / (residuals - 6); ResidualModel::covariance in general), is below
  /// this many standard deviations. Whether 1e-5 m is a small step depends on how tightly the data pins the
  /// pose: where it pins a direction finer than the epsilons, they stop a run that still creeps along it. Pairs
  /// that agree to better than 1 um RMS (exact synthetic copies) leave only float rounding to measure against:
  /// there the epsilons alone decide. Unset (the default, and so in the pipeline's settings): off;
  /// `recal register` uses 0.1.
  std::optional<double> step_epsilon_sigma;
  /// Maximum similar iterations: stop once this many iterations in a row failed to lower the best MSE so far by
  /// more than similar_mse_relative (relative). Catches an estimate oscillating around a minimum.
  std::optional<int> max_similar_iterations;
  double similar_mse_relative = 1e-3;
  /// Two-cycle, the other face of an oscillation (reported as kMaxSimilarIterations, status converged): near the
  /// optimum nearest-neighbour pairs can alternate between two sets, so the estimate alternates between two poses
  /// and every update has the same, non-vanishing size; the relative transformation test then never holds. This
  /// criterion holds once, cycle_iterations times in a row, the estimate came back to within the relative
  /// transformation epsilons (translation_epsilon_m, rotation_epsilon_deg) of where it was two iterations before
  /// (with step_epsilon_sigma set, also closer to it than half the last update: a creep of small steps is no
  /// return) while the two poses it alternates between are at most cycle_max_step_m and cycle_max_step_deg apart
  /// (a wide swing is no optimum). Off when unset or when both relative epsilons are unset.
  std::optional<int> cycle_iterations = 2;
  double cycle_max_step_m = 1e-3;
  double cycle_max_step_deg = 0.1;
  /// Relative MSE: converged once |MSE_k - MSE_k-1| <= this x MSE_k-1.
  std::optional<double> relative_mse;

  /// Throws recal::Error (kUsage) for values that cannot work (negative thresholds, max_iterations < 1, ...).
  void validate() const;
};

/// Evaluates the criteria iteration by iteration; one monitor per run (per level). Thread-safety: update() changes
/// its state; not shared.
class ConvergenceMonitor {
 public:
  ConvergenceMonitor(const ConvergenceCriteria& criteria, const Eigen::Isometry3d& initial_centred);

  /// Called after iteration `iteration` (1-based) moved the centred estimate from `before` to `after`; `mse_m2`
  /// is the MSE of the pairs that iteration used and `step_sigma` the update's Mahalanobis length (see
  /// step_epsilon_sigma; 0 where the caller knows no uncertainty). Returns the criterion that holds, or kNone.
  StopCriterion check(int iteration, const Eigen::Isometry3d& before, const Eigen::Isometry3d& after, double mse_m2,
                      double step_sigma = 0.0);

 private:
  // True when the estimate returned close to where it was two iterations before, with a narrow swing.
  bool returned_after_two(const Eigen::Isometry3d& before, const Eigen::Isometry3d& after) const;

  ConvergenceCriteria criteria_;
  Eigen::Isometry3d initial_;
  double previous_mse_ = -1;
  double best_mse_ = -1;
  int similar_run_ = 0;
  std::optional<Eigen::Isometry3d> two_before_;  // the estimate before `before`, once there was one
  int cycle_run_ = 0;
};

}  // namespace recal
