#pragma once
// What the experiments on simulated work cells share: frames of a simulated recording, clouds in the study's world
// frame, thread CPU time, and the pose of a camera-frame motion seen in another frame.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/point_cloud.hpp"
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

/// "ok" / "wrong" / "rejected" style labels and common number formats for the summaries.
std::string mm_text(double metres, int digits = 2);

}  // namespace recal::experiments
