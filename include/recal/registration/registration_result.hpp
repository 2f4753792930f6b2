#pragma once
// What a registration run returns. Data-driven failure is a status here, never an exception.
//
// Frames: T_target_source maps source coordinates into the target frame (p_target = T * p_source). The Hessian,
// gradient and covariance are for the perturbation T_target_source <- exp(xi) T_target_source with xi = [w; v]
// ([rad]; [m]) about the target frame's origin; the degeneracy report analyses the same information about the
// data's centroid (see degeneracy.hpp).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "recal/core/pose.hpp"
#include "recal/registration/convergence.hpp"
#include "recal/registration/degeneracy.hpp"

namespace recal {

enum class RegistrationStatus {
  kConverged,              ///< a convergence criterion held
  kMaxIterations,          ///< the iteration budget ran out first
  kDiverged,               ///< the estimate left the bound around the initial guess, or the solver failed
  kTooFewCorrespondences,  ///< not enough pairs to estimate a pose
  kDegenerate,             ///< converged, but the data leaves some motion unconstrained (see degeneracy); a run
                           ///< that ran out of iterations stays kMaxIterations whatever its free directions
  /// Stopped, but not at a minimum of the method's own cost: a model whose H is the exact Hessian of its cost (NDT)
  /// found it flat or curving down in a direction the geometry constrains (a stop on a plateau or a saddle of the
  /// score, far from its optimum).
  kNotConverged,
};

std::string to_string(RegistrationStatus status);

/// One iteration, for the optional trace.
struct IterationRecord {
  int level = 0;                 ///< coarse-to-fine level (0 = the first level run)
  int iteration = 0;             ///< 1-based within the level
  std::size_t num_correspondences = 0;
  std::size_t num_inliers = 0;   ///< after rejectors
  double mse_m2 = 0;             ///< eq. (32) for the pairs of this iteration
  double cost = 0;               ///< the model's cost before the update
  double kernel_scale = 0;       ///< robust kernel scale used (0 without a kernel)
  double step_translation_m = 0; ///< how far this update moved the source centroid [m]
  double step_rotation_deg = 0;  ///< rotation of this update [deg]
  double step_sigma = 0;         ///< this update in standard deviations of the estimate (step_epsilon_sigma)
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< after the update
};

struct RegistrationResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  RegistrationStatus status = RegistrationStatus::kTooFewCorrespondences;
  StopCriterion criterion = StopCriterion::kNone;  ///< the criterion that ended the last level
  int iterations = 0;                              ///< summed over levels

  std::size_t num_source_points = 0;    ///< usable source points of the last level
  std::size_t num_correspondences = 0;  ///< pairs at the final pose (after the distance gate)
  std::size_t num_inliers = 0;          ///< pairs at the final pose that survived the rejectors
  double fitness = 0;                   ///< num_inliers / num_source_points
  double inlier_rmse_m = 0;             ///< RMS distance of the inlier pairs [m]
  double mse_m2 = 0;                    ///< the study's eq. (32) at the final pose [m^2]

  Matrix6d hessian = Matrix6d::Zero();     ///< the method's H at the final pose (target-frame tangent)
  Vector6d gradient = Vector6d::Zero();    ///< the method's b at the final pose
  double final_cost = 0;                   ///< the method's cost at the final pose
  double residual_variance = 0;            ///< sigma^2 = 2 cost / (residuals - 6)
  Matrix6d covariance = Matrix6d::Zero();  ///< of xi (target-frame tangent), [rad^2, rad m; m rad, m^2]
  DegeneracyReport degeneracy;

  std::vector<IterationRecord> trace;  ///< filled when asked for
  double time_ms = 0;                  ///< wall time of the registration (preparation and all levels) [ms]

  bool ok() const { return status == RegistrationStatus::kConverged; }
};

}  // namespace recal
