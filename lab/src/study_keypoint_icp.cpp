#include "recal/lab/study_keypoint_icp.hpp"

#include <chrono>

#include "recal/core/error.hpp"
#include "recal/geometry/normals.hpp"

namespace recal {
namespace {

// The keypoints as an unorganized cloud in the camera frame, without those below the floor cut.
PointCloud keypoint_cloud(const KeypointFrame& frame, const std::optional<double>& floor_z) {
  PointCloud cloud;
  for (const Eigen::Vector3d& p : frame.points) {
    if (floor_z && (frame.calibration.T_world_camera * p).z() < *floor_z) continue;
    cloud.push_back(p.cast<float>());
  }
  return cloud;
}

}  // namespace

StudyKeypointIcpResult study_keypoint_icp(const KeypointFrame& reference, const KeypointFrame& current,
                                          const StudyKeypointIcpOptions& options,
                                          const Eigen::Isometry3d& initial_T_reference_current) {
  if (options.method != RegistrationMethod::kIcp && options.method != RegistrationMethod::kNicp) {
    throw Error("study keypoint ICP: the study ran ICP and NICP on keypoints, not " + to_string(options.method),
                ErrorKind::kUsage);
  }
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed_ms = [&start] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  StudyKeypointIcpResult result;
  PointCloud target = keypoint_cloud(reference, options.floor_below_world_z_m);
  const PointCloud source = keypoint_cloud(current, options.floor_below_world_z_m);
  result.reference_points = target.size();
  result.current_points = source.size();

  RegistrationSettings settings;
  settings.method = options.method;
  settings.association = AssociationKind::kKdTree;
  settings.max_correspondence_distance_m = options.max_correspondence_m;
  settings.criteria.max_iterations = options.max_iterations;
  settings.criteria.translation_epsilon_m = options.translation_epsilon_m;
  settings.criteria.rotation_epsilon_deg = options.rotation_epsilon_deg;
  settings.num_threads = options.num_threads;
  if (options.method == RegistrationMethod::kNicp && target.size() >= static_cast<std::size_t>(options.normal_neighbours)) {
    NormalOptions normals;
    normals.k = options.normal_neighbours;
    normals.num_threads = options.num_threads;
    estimate_normals(target, normals);  // the camera (origin) is the viewpoint
  }
  if (target.empty() || source.empty() ||
      (options.method == RegistrationMethod::kNicp && !target.has_normals())) {
    result.registration.status = RegistrationStatus::kTooFewCorrespondences;
    result.time_ms = elapsed_ms();
    return result;
  }
  result.registration = register_clouds(source, target, settings, initial_T_reference_current);
  result.T_reference_current = result.registration.T_target_source;
  result.time_ms = elapsed_ms();
  return result;
}

}  // namespace recal
