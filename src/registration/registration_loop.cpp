#include "recal/registration/engine/registration_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "recal/core/error.hpp"
#include "tangent_solve.hpp"

namespace recal {

std::string to_string(RegistrationStatus status) {
  switch (status) {
    case RegistrationStatus::kConverged: return "converged";
    case RegistrationStatus::kMaxIterations: return "max_iterations";
    case RegistrationStatus::kDiverged: return "diverged";
    case RegistrationStatus::kTooFewCorrespondences: return "too_few_correspondences";
    case RegistrationStatus::kDegenerate: return "degenerate";
    case RegistrationStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

namespace {

struct PairStatistics {
  std::size_t count = 0;
  double mean_sq = 0;  // mean squared distance [m^2]
};

PairStatistics statistics(const Correspondences& pairs) {
  PairStatistics s;
  double sum = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!pairs.matched(i)) continue;
    ++s.count;
    sum += pairs.distance_sq[i];
  }
  s.mean_sq = s.count > 0 ? sum / static_cast<double>(s.count) : 0.0;
  return s;
}

RegistrationStatus status_for(StopCriterion criterion) {
  switch (criterion) {
    case StopCriterion::kAbsoluteMse:
    case StopCriterion::kRelativeTransformation:
    case StopCriterion::kRelativeMse:
    case StopCriterion::kMaxSimilarIterations: return RegistrationStatus::kConverged;
    case StopCriterion::kMaxIterations: return RegistrationStatus::kMaxIterations;
    case StopCriterion::kAbsoluteTransformation:
    case StopCriterion::kSolverFailure: return RegistrationStatus::kDiverged;
    case StopCriterion::kNone:
    case StopCriterion::kTooFewCorrespondences: break;
  }
  return RegistrationStatus::kTooFewCorrespondences;
}

// Rounding in repeated compositions slowly de-orthonormalises R; project back every iteration.
Eigen::Isometry3d reorthonormalised(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return out;
}

// The update T -> T_next in standard deviations of the estimate: sqrt(xi^T C^+ xi), C the model's covariance at
// this iteration (sigma^2 H^+ for the least-squares models, so sqrt(xi^T H xi / sigma^2) on H's range). C is
// inverted in the scale-normalised space (rotation as displacement at the data's length scale).
double step_in_sigmas(const ResidualModel& model, const LinearSystem& system, double length_scale_m,
                      const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_next) {
  const Vector6d xi = se3_log(T_next * T.inverse());
  const Matrix6d information = detail::pseudo_inverse(model.covariance(system, length_scale_m), 1.0 / length_scale_m);
  return std::sqrt(std::max(0.0, xi.dot(information * xi)));
}

// The loop's buffers, allocated once per run and reused by every iteration.
struct Workspace {
  Correspondences pairs;
  std::vector<double> weights;  // the robust kernel's weight per source element (empty without a kernel)
};

void validate(const RegistrationPieces& pieces, const LoopSettings& settings) {
  if (pieces.associator == nullptr || pieces.model == nullptr) {
    throw Error("registration loop: an associator and a residual model are required", ErrorKind::kUsage);
  }
  for (const Rejector* rejector : pieces.rejectors) {
    if (rejector == nullptr) throw Error("registration loop: null rejector", ErrorKind::kUsage);
  }
  if (pieces.kernel != nullptr && !pieces.kernel_scale.adaptive && !(pieces.kernel_scale.value > 0)) {
    throw Error("registration loop: a fixed kernel scale must be positive", ErrorKind::kUsage);
  }
  if (settings.min_correspondences < 3) {
    throw Error("registration loop: min_correspondences must be at least 3", ErrorKind::kUsage);
  }
  if (settings.num_threads < 1) throw Error("registration loop: num_threads must be at least 1", ErrorKind::kUsage);
  if (!(settings.degeneracy_threshold >= 0 && settings.degeneracy_threshold < 1)) {
    throw Error("registration loop: degeneracy_threshold must be in [0, 1)", ErrorKind::kUsage);
  }
  settings.criteria.validate();
}

}  // namespace

RegistrationResult run_registration_loop(const RegistrationProblem& problem, const RegistrationPieces& pieces,
                                         const Eigen::Isometry3d& initial_T_target_source,
                                         const LoopSettings& settings) {
  validate(pieces, settings);
  const auto start = std::chrono::steady_clock::now();
  // A small problem runs on fewer threads (see min_points_per_thread); results do not depend on the count.
  const std::size_t per_thread = std::max<std::size_t>(1, settings.min_points_per_thread);
  const int threads = static_cast<int>(std::clamp<std::size_t>(problem.source().size() / per_thread, 1,
                                                               static_cast<std::size_t>(settings.num_threads)));
  RegistrationResult result;
  result.num_source_points = problem.source().size();

  Workspace ws;
  LinearSystem system;
  Eigen::Isometry3d T = problem.to_centred(initial_T_target_source);
  ConvergenceMonitor monitor(settings.criteria, T);
  StopCriterion stop = StopCriterion::kNone;
  int iterations = 0;
  while (stop == StopCriterion::kNone) {
    pieces.associator->associate(T, threads, ws.pairs);                     // 1. associate
    const PairStatistics associated = statistics(ws.pairs);                // eq. (32) over the associated pairs
    for (const Rejector* rejector : pieces.rejectors) rejector->reject(T, threads, ws.pairs);  // 2. reject
    const std::size_t inliers = pieces.rejectors.empty() ? associated.count : ws.pairs.count_matched();
    if (inliers < settings.min_correspondences) {
      stop = StopCriterion::kTooFewCorrespondences;
      break;
    }
    // 3. linearise, each pair weighted by the robust kernel at T (IRLS)
    const double scale = pieces.model->linearise_reweighted(problem, T, ws.pairs, pieces.kernel, pieces.kernel_scale,
                                                            threads, ws.weights, system);
    Eigen::Isometry3d T_next;
    if (!pieces.model->update(problem, T, system, ws.pairs, ws.weights, threads, T_next) ||  // 4. solve, update
        !T_next.matrix().allFinite()) {
      stop = StopCriterion::kSolverFailure;
      break;
    }
    T_next = reorthonormalised(T_next);
    ++iterations;
    const double step_sigma = settings.criteria.step_epsilon_sigma || settings.keep_trace
                                  ? step_in_sigmas(*pieces.model, system, problem.length_scale_m(), T, T_next)
                                  : 0.0;
    stop = monitor.check(iterations, T, T_next, associated.mean_sq, step_sigma);  // 5. criteria
    if (settings.keep_trace) {
      IterationRecord record;
      record.level = settings.level;
      record.iteration = iterations;
      record.num_correspondences = associated.count;
      record.num_inliers = inliers;
      record.mse_m2 = associated.mean_sq;
      record.cost = system.cost;
      record.kernel_scale = scale;
      record.step_translation_m = translation_distance_m(T_next, T);
      record.step_rotation_deg = rad_to_deg(rotation_distance_rad(T_next, T));
      record.step_sigma = step_sigma;
      record.T_target_source = problem.from_centred(T_next);
      result.trace.push_back(record);
    }
    T = T_next;
  }
  result.iterations = iterations;
  result.criterion = stop;
  result.status = status_for(stop);
  result.T_target_source = problem.from_centred(T);

  // Statistics, H and covariance at the pose actually returned.
  pieces.associator->associate(T, threads, ws.pairs);
  const PairStatistics final_pairs = statistics(ws.pairs);
  result.num_correspondences = final_pairs.count;
  result.mse_m2 = final_pairs.mean_sq;
  for (const Rejector* rejector : pieces.rejectors) rejector->reject(T, threads, ws.pairs);
  const PairStatistics final_inliers = pieces.rejectors.empty() ? final_pairs : statistics(ws.pairs);
  result.num_inliers = final_inliers.count;
  result.inlier_rmse_m = std::sqrt(final_inliers.mean_sq);
  result.fitness = result.num_source_points > 0
                       ? static_cast<double>(result.num_inliers) / static_cast<double>(result.num_source_points)
                       : 0.0;
  if (result.num_inliers >= settings.min_correspondences) {
    pieces.model->linearise_reweighted(problem, T, ws.pairs, pieces.kernel, pieces.kernel_scale, threads, ws.weights,
                                       system);
    const Matrix6d A = problem.centred_to_target_tangent();
    const Matrix6d A_inverse = A.inverse();
    result.hessian = A_inverse.transpose() * system.H * A_inverse;
    result.gradient = A_inverse.transpose() * system.b;
    result.final_cost = system.cost;
    result.residual_variance = system.num_residuals > 6 ? 2.0 * system.cost / (system.num_residuals - 6.0) : 0.0;
    result.covariance = A * pieces.model->covariance(system, problem.length_scale_m()) * A.transpose();
    Matrix6d H_geometry = system.H;
    if (pieces.degeneracy_model != nullptr && pieces.degeneracy_model != pieces.model) {
      LinearSystem geometry;
      pieces.degeneracy_model->linearise(problem, T, ws.pairs, ws.weights, threads, geometry);
      H_geometry = geometry.H;
    }
    result.degeneracy = analyse_degeneracy(H_geometry, problem.length_scale_m(), settings.degeneracy_threshold);
    // Only an optimum can be degenerate: a run that spent its budget far from one is reported as such, whatever
    // its free directions (GICP on the bunny turned 25 degrees ends 34 mm RMSE away after 50 iterations).
    if (result.status == RegistrationStatus::kConverged && result.degeneracy.degenerate_dofs > 0) {
      result.status = RegistrationStatus::kDegenerate;
    } else if (result.status == RegistrationStatus::kConverged && pieces.model->exact_hessian()) {
      // The geometry pins every direction down; at a minimum of the cost its Hessian does too.
      const DegeneracyReport curvature =
          analyse_degeneracy(system.H, problem.length_scale_m(), settings.degeneracy_threshold);
      if (!curvature.analysed || curvature.degenerate_dofs > 0) result.status = RegistrationStatus::kNotConverged;
    }
  } else if (result.status != RegistrationStatus::kDiverged) {
    result.status = RegistrationStatus::kTooFewCorrespondences;
  }
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace recal
