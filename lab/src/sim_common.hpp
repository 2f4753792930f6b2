#pragma once
// What the experiments on simulated work cells share: frames of a simulated recording, clouds in the study's world
// frame, thread CPU time, and the pose of a camera-frame motion seen in another frame.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/lab/methods.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

/// The frames of a simulated recording, in order.
std::vector<Frame> frames_of(const sim::SimulatedRecording& recording);

/// CPU time of the calling thread [ms] (CLOCK_THREAD_CPUTIME_ID): on a machine shared with other work this is the
/// single-thread cost of what ran, where wall time also counts the time the thread waited for a core.
double thread_cpu_ms();

/// What the study's clouds were: a frame backprojected and mapped into the world frame with the calibration as it
/// was (T_world_camera of `calibration`), every valid pixel kept, with organized-window normals (oriented to the
/// camera) and, when `covariances`, GICP covariances; invalid pixels dropped (unorganized result). `step` > 1 keeps
/// every step-th pixel in each direction (reduced grids).
PointCloud study_world_cloud(const Frame& frame, const Calibration& calibration, bool covariances, int step = 1);

/// A motion T_a_b given in frame b (e.g. the camera) expressed in frame w, where T_w_b maps b into w:
/// T_w_b * T * T_w_b^-1.
Eigen::Isometry3d expressed_in(const Eigen::Isometry3d& T_w_b, const Eigen::Isometry3d& T);

/// A dense registration of two clouds in the world frame of one calibration, judged as the camera motion it implies.
struct WorldRegistration {
  std::string status;  ///< the registration's status
  int iterations = 0;
  double mse_m2 = 0;   ///< the study's eq. (32) over source points with a target point within 0.5 m [m^2]
  PoseError error;     ///< T_reference_current implied, against the truth; max displacement over the source cloud
  bool correct = false;
  double cpu_ms = 0;   ///< CPU time of the calling thread
  double wall_ms = 0;
  std::size_t source_points = 0, target_points = 0;
};

/// Runs `method` from the identity on world-frame clouds (current = source, reference = target, both mapped with
/// T_world_camera) and judges the motion T_world_camera^-1 T T_world_camera against the true T_reference_current.
WorldRegistration register_in_world(const MethodSpec& method, const PointCloud& source, const PointCloud& target,
                                    const Eigen::Isometry3d& T_world_camera,
                                    const Eigen::Isometry3d& true_T_reference_current,
                                    const CorrectnessThresholds& thresholds);

/// Metres as millimetres with `digits` decimals ("-" for NaN).
std::string mm_text(double metres, int digits = 2);

}  // namespace recal::experiments
