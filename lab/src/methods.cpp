#include "recal/lab/methods.hpp"

#include <algorithm>
#include <chrono>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal::experiments {

MethodOutcome run_method(const MethodSpec& spec, const PointCloud& source, const PointCloud& target,
                         const Eigen::Isometry3d& initial_T_target_source, const Viewpoints& viewpoints) {
  const auto start = std::chrono::steady_clock::now();
  MethodOutcome outcome;
  Eigen::Isometry3d initial = initial_T_target_source;
  if (spec.global) {
    GlobalRegistrationOptions options = *spec.global;
    options.source_viewpoint = viewpoints.source;
    options.target_viewpoint = viewpoints.target;
    const GlobalRegistrationResult global = register_global(source, target, options);
    outcome.global_status = global.status;
    if (global.success()) initial = global.T_target_source;
  }
  const RegistrationResult fine = register_clouds(source, target, spec.fine, initial);
  outcome.T_target_source = fine.T_target_source;
  outcome.status = fine.status;
  outcome.criterion = fine.criterion;
  outcome.iterations = fine.iterations;
  outcome.mse_m2 = nearest_neighbour_mse_m2(source, target, fine.T_target_source);
  outcome.num_correspondences = fine.num_correspondences;
  outcome.fitness = fine.fitness;
  outcome.trace = fine.trace;
  outcome.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

double nearest_neighbour_mse_m2(const PointCloud& source, const PointCloud& target,
                                const Eigen::Isometry3d& T_target_source, double max_distance_m) {
  const KdTree tree(target);
  if (tree.empty()) throw Error("nearest_neighbour_mse_m2: the target has no valid point", ErrorKind::kUsage);
  double sum = 0;
  std::size_t n = 0;
  Neighbor nearest;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (!source.is_valid(i)) continue;
    const Eigen::Vector3d p = T_target_source * source.points[i].cast<double>();
    if (!p.allFinite() || !tree.nearest(p.cast<float>(), nearest)) continue;
    // The distance again in double: float would floor an exact alignment far from the origin at ~1e-13 m^2.
    const double d2 = (target.points[nearest.index].cast<double>() - p).squaredNorm();
    if (d2 > max_distance_m * max_distance_m) continue;
    sum += d2;
    ++n;
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const PointCloud* source) {
  PoseError e;
  e.translation_m = translation_distance_m(estimate, truth);
  e.rotation_deg = rad_to_deg(rotation_distance_rad(estimate, truth));
  if (source) {
    for (std::size_t i = 0; i < source->size(); ++i) {
      if (!source->is_valid(i)) continue;
      const Eigen::Vector3d p = source->points[i].cast<double>();
      e.max_displacement_m = std::max(e.max_displacement_m, (estimate * p - truth * p).norm());
    }
  }
  return e;
}

bool is_correct(const PoseError& error, const CorrectnessThresholds& thresholds) {
  return error.translation_m <= thresholds.translation_m && error.rotation_deg <= thresholds.rotation_deg;
}

JudgedOutcome run_and_judge(const MethodSpec& spec, const PointCloud& source, const PointCloud& target,
                            const Eigen::Isometry3d& initial_T_target_source, const Viewpoints& viewpoints,
                            const Eigen::Isometry3d& truth, const CorrectnessThresholds& thresholds) {
  JudgedOutcome judged;
  judged.outcome = run_method(spec, source, target, initial_T_target_source, viewpoints);
  judged.error = pose_error(judged.outcome.T_target_source, truth, &source);
  judged.correct = is_correct(judged.error, thresholds);
  return judged;
}

}  // namespace recal::experiments
