#include "recal/registration/convergence.hpp"

#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

std::string to_string(StopCriterion criterion) {
  switch (criterion) {
    case StopCriterion::kNone: return "none";
    case StopCriterion::kAbsoluteMse: return "absolute_mse";
    case StopCriterion::kMaxIterations: return "max_iterations";
    case StopCriterion::kAbsoluteTransformation: return "absolute_transformation";
    case StopCriterion::kRelativeTransformation: return "relative_transformation";
    case StopCriterion::kMaxSimilarIterations: return "max_similar_iterations";
    case StopCriterion::kRelativeMse: return "relative_mse";
    case StopCriterion::kTooFewCorrespondences: return "too_few_correspondences";
    case StopCriterion::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

void ConvergenceCriteria::validate() const {
  auto check = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("convergence criteria: ") + what, ErrorKind::kUsage);
  };
  check(max_iterations >= 1, "max_iterations must be at least 1");
  check(!absolute_mse_m2 || *absolute_mse_m2 >= 0, "absolute_mse_m2 must not be negative");
  check(!max_translation_from_initial_m || *max_translation_from_initial_m > 0,
        "max_translation_from_initial_m must be positive");
  check(!max_rotation_from_initial_deg || *max_rotation_from_initial_deg > 0,
        "max_rotation_from_initial_deg must be positive");
  check(!translation_epsilon_m || *translation_epsilon_m >= 0, "translation_epsilon_m must not be negative");
  check(!rotation_epsilon_deg || *rotation_epsilon_deg >= 0, "rotation_epsilon_deg must not be negative");
  check(!step_epsilon_sigma || *step_epsilon_sigma > 0, "step_epsilon_sigma must be positive");
  check(!max_similar_iterations || *max_similar_iterations >= 1, "max_similar_iterations must be at least 1");
  check(similar_mse_relative >= 0, "similar_mse_relative must not be negative");
  check(!relative_mse || *relative_mse >= 0, "relative_mse must not be negative");
  check(!cycle_iterations || *cycle_iterations >= 1, "cycle_iterations must be at least 1");
  check(cycle_max_step_m >= 0 && cycle_max_step_deg >= 0, "cycle_max_step_m and cycle_max_step_deg must not be negative");
}

ConvergenceMonitor::ConvergenceMonitor(const ConvergenceCriteria& criteria, const Eigen::Isometry3d& initial_centred)
    : criteria_(criteria), initial_(initial_centred) {
  criteria_.validate();
}

StopCriterion ConvergenceMonitor::check(int iteration, const Eigen::Isometry3d& before, const Eigen::Isometry3d& after,
                                        double mse_m2, double step_sigma) {
  // Divergence first: a run that left its bound must never be reported as converged.
  const double from_initial_m = translation_distance_m(after, initial_);
  const double from_initial_deg = rad_to_deg(rotation_distance_rad(after, initial_));
  if ((criteria_.max_translation_from_initial_m && from_initial_m > *criteria_.max_translation_from_initial_m) ||
      (criteria_.max_rotation_from_initial_deg && from_initial_deg > *criteria_.max_rotation_from_initial_deg)) {
    return StopCriterion::kAbsoluteTransformation;
  }
  if (criteria_.absolute_mse_m2 && mse_m2 <= *criteria_.absolute_mse_m2) return StopCriterion::kAbsoluteMse;

  // In the centred frame the translation of a pose is where the source centroid lands.
  if (criteria_.translation_epsilon_m || criteria_.rotation_epsilon_deg) {
    const bool small_translation =
        !criteria_.translation_epsilon_m || translation_distance_m(after, before) < *criteria_.translation_epsilon_m;
    const bool small_rotation = !criteria_.rotation_epsilon_deg ||
                                rad_to_deg(rotation_distance_rad(after, before)) < *criteria_.rotation_epsilon_deg;
    // Below 1 um RMS the residual variance is float rounding, against which every update looks long.
    constexpr double kExactFitMseM2 = 1e-12;
    const bool small_against_uncertainty =
        !criteria_.step_epsilon_sigma || step_sigma < *criteria_.step_epsilon_sigma || mse_m2 < kExactFitMseM2;
    if (small_translation && small_rotation && small_against_uncertainty) return StopCriterion::kRelativeTransformation;
  }

  if (criteria_.relative_mse && previous_mse_ >= 0 &&
      std::abs(mse_m2 - previous_mse_) <= *criteria_.relative_mse * previous_mse_) {
    return StopCriterion::kRelativeMse;
  }
  previous_mse_ = mse_m2;

  if (criteria_.max_similar_iterations) {
    if (best_mse_ >= 0 && !(mse_m2 < best_mse_ * (1.0 - criteria_.similar_mse_relative))) {
      if (++similar_run_ >= *criteria_.max_similar_iterations) return StopCriterion::kMaxSimilarIterations;
    } else {
      similar_run_ = 0;
    }
    if (best_mse_ < 0 || mse_m2 < best_mse_) best_mse_ = mse_m2;
  }

  if (criteria_.cycle_iterations && (criteria_.translation_epsilon_m || criteria_.rotation_epsilon_deg)) {
    cycle_run_ = returned_after_two(before, after) ? cycle_run_ + 1 : 0;
    two_before_ = before;
    if (cycle_run_ >= *criteria_.cycle_iterations) return StopCriterion::kMaxSimilarIterations;
  }

  if (iteration >= criteria_.max_iterations) return StopCriterion::kMaxIterations;
  return StopCriterion::kNone;
}

bool ConvergenceMonitor::returned_after_two(const Eigen::Isometry3d& before, const Eigen::Isometry3d& after) const {
  if (!two_before_) return false;
  const bool back_translation = !criteria_.translation_epsilon_m ||
                                translation_distance_m(after, *two_before_) < *criteria_.translation_epsilon_m;
  const bool back_rotation = !criteria_.rotation_epsilon_deg || rad_to_deg(rotation_distance_rad(after, *two_before_)) <
                                                                     *criteria_.rotation_epsilon_deg;
  const double step_m = translation_distance_m(after, before);
  const double step_deg = rad_to_deg(rotation_distance_rad(after, before));
  const bool narrow = step_m <= criteria_.cycle_max_step_m && step_deg <= criteria_.cycle_max_step_deg;
  // Without step_epsilon_sigma an update below the epsilons has already stopped the run, so the poses seen here
  // are an epsilon or more apart. With it, a creep of updates below half the epsilons goes on and lands within them
  // of where it was two iterations before without having come back: a return must be closer to that pose than half
  // the last update.
  const bool returned = !criteria_.step_epsilon_sigma ||
                        translation_distance_m(after, *two_before_) < 0.5 * step_m ||
                        rad_to_deg(rotation_distance_rad(after, *two_before_)) < 0.5 * step_deg;
  return back_translation && back_rotation && narrow && returned;
}

}  // namespace recal
