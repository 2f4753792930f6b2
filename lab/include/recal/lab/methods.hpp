#pragma once
// The registration methods an experiment compares, and how one registration is judged against the truth.
//
// A method is a fine registration (register_clouds: ICP, NICP, GICP, NDT, symmetric) optionally preceded by global
// registration (FPFH + RANSAC, register_global) whose pose becomes the fine stage's initial guess: recal's
// "global+fine" pipeline, which needs no initial guess.
//
// Frames: T_target_source maps source coordinates into the target frame. Units: metres, degrees in _deg fields.
// Thread-safety: pure functions of their arguments.

#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/point_cloud.hpp"
#include "recal/registration/global_registration.hpp"
#include "recal/registration/registration.hpp"

namespace recal::experiments {

struct MethodSpec {
  std::string name;                               ///< column value in the CSV and legend label
  RegistrationSettings fine;                      ///< the registration loop's settings
  std::optional<GlobalRegistrationOptions> global;  ///< set: global registration first
};

/// The camera centres of the two clouds [m, each cloud's frame]: global registration orients normals towards them.
struct Viewpoints {
  Eigen::Vector3f source = Eigen::Vector3f::Zero();
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
};

struct MethodOutcome {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  RegistrationStatus status = RegistrationStatus::kTooFewCorrespondences;
  StopCriterion criterion = StopCriterion::kNone;
  int iterations = 0;       ///< of the fine stage
  /// The study's eq. (32) at the final pose, evaluated the same way for every method: the mean squared distance
  /// of every source point to its nearest target point, without a distance gate (as the study's phase 1, which
  /// rejected nothing) [m^2]. The loop's own MSE is not comparable across methods (NDT measures to cell means,
  /// gated methods leave far points out).
  double mse_m2 = 0;
  std::size_t num_correspondences = 0;  ///< pairs the fine stage had at its final pose (after its gate)
  double fitness = 0;       ///< inliers / usable source points at the final pose
  double time_ms = 0;       ///< global (when run) + fine, wall time [ms]
  /// Global stage only: its status; when it failed the fine stage started from the caller's initial guess.
  std::optional<GlobalRegistrationStatus> global_status;
  std::vector<IterationRecord> trace;  ///< fine stage, when spec.fine.keep_trace
};

/// Runs `spec` on the pair (clouds carry the normals the method needs). Throws recal::Error for bad input (as
/// register_clouds and register_global do); every data-driven failure is in the outcome.
MethodOutcome run_method(const MethodSpec& spec, const PointCloud& source, const PointCloud& target,
                         const Eigen::Isometry3d& initial_T_target_source, const Viewpoints& viewpoints = {});

/// The study's eq. (32) with nearest neighbours: mean over the valid source points of the squared distance from
/// T_target_source x p to the closest target point [m^2] (0 for an empty source; throws recal::Error (kUsage) for
/// an empty target). With a finite `max_distance_m`, only the source points whose nearest target point lies within
/// it count (the study's phases 2 and 3, which rejected pairs farther than 0.5 m).
double nearest_neighbour_mse_m2(const PointCloud& source, const PointCloud& target,
                                const Eigen::Isometry3d& T_target_source,
                                double max_distance_m = std::numeric_limits<double>::infinity());

/// An estimate against the true T_target_source.
struct PoseError {
  double translation_m = 0;       ///< |t_estimate - t_truth| [m]
  double rotation_deg = 0;        ///< angle of R_estimate^T R_truth [deg]
  /// Largest distance between where the estimate and the truth put a point of the source cloud [m]: the error
  /// that matters for the cloud, whatever its distance from the origin (0 when no cloud was given).
  double max_displacement_m = 0;
};

PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth,
                     const PointCloud* source = nullptr);

/// When an estimate counts as correct.
struct CorrectnessThresholds {
  double translation_m = 0.01;  ///< [m]
  double rotation_deg = 1.0;    ///< [deg]
};

bool is_correct(const PoseError& error, const CorrectnessThresholds& thresholds);

/// One registration judged against the truth.
struct JudgedOutcome {
  MethodOutcome outcome;
  PoseError error;  ///< with the source cloud's max displacement
  bool correct = false;
};

/// run_method, then pose_error against `truth` (T_target_source) and is_correct.
JudgedOutcome run_and_judge(const MethodSpec& spec, const PointCloud& source, const PointCloud& target,
                            const Eigen::Isometry3d& initial_T_target_source, const Viewpoints& viewpoints,
                            const Eigen::Isometry3d& truth, const CorrectnessThresholds& thresholds);

}  // namespace recal::experiments
