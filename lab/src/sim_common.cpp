#include "sim_common.hpp"

#include <ctime>

#include "recal/geometry/backproject.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/lab/report.hpp"
#include "recal/registration/registration.hpp"

namespace recal::experiments {

std::vector<Frame> frames_of(const sim::SimulatedRecording& recording) {
  std::vector<Frame> frames;
  frames.reserve(recording.frames.size());
  for (const sim::SimulatedFrame& f : recording.frames) frames.push_back(f.frame);
  return frames;
}

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

PointCloud study_world_cloud(const Frame& frame, const Calibration& calibration, bool covariances, int step) {
  PointCloud cloud = backproject(frame, calibration, calibration.T_world_camera);
  if (step > 1) cloud = subsample_grid(cloud, step);
  const Eigen::Vector3f camera_centre = calibration.T_world_camera.translation().cast<float>();
  NormalOptions normals;
  normals.viewpoint = camera_centre;
  estimate_normals(cloud, normals);
  if (covariances) {
    CovarianceOptions options;
    options.viewpoint = camera_centre;
    estimate_covariances(cloud, options);
  }
  return drop_invalid(cloud);
}

Eigen::Isometry3d expressed_in(const Eigen::Isometry3d& T_w_b, const Eigen::Isometry3d& T) {
  return T_w_b * T * T_w_b.inverse();
}

WorldRegistration register_in_world(const MethodSpec& method, const PointCloud& source, const PointCloud& target,
                                    const Eigen::Isometry3d& T_world_camera,
                                    const Eigen::Isometry3d& true_T_reference_current,
                                    const CorrectnessThresholds& thresholds) {
  WorldRegistration r;
  const double cpu_start = thread_cpu_ms();
  const MethodOutcome outcome = run_method(method, source, target, Eigen::Isometry3d::Identity());
  r.cpu_ms = thread_cpu_ms() - cpu_start;
  r.wall_ms = outcome.time_ms;
  r.status = to_string(outcome.status);
  r.iterations = outcome.iterations;
  r.mse_m2 = nearest_neighbour_mse_m2(source, target, outcome.T_target_source, 0.5);
  r.error = pose_error(expressed_in(T_world_camera.inverse(), outcome.T_target_source), true_T_reference_current);
  r.error.max_displacement_m =
      pose_error(outcome.T_target_source, expressed_in(T_world_camera, true_T_reference_current), &source)
          .max_displacement_m;
  r.correct = is_correct(r.error, thresholds);
  r.source_points = source.size();
  r.target_points = target.size();
  return r;
}

std::string mm_text(double metres, int digits) { return fixed_text(1e3 * metres, digits); }

}  // namespace recal::experiments
