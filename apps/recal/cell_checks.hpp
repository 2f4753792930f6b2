#pragma once
// Is a work cell's set-up plausible: the camera's pose and the bench's workspace box in calibration.json, checked
// where they are typed (recal calibration set), where a bench-moved recalibration needs them, and shown by
// recal info. Typed by hand, a pose in millimetres or a box in another frame passes every format check and then
// fails a recalibration far from its cause (bench-moved mode as coarse_failed, too_few_correspondences).

#include <Eigen/Geometry>
#include <string>

#include "recal/core/box.hpp"
#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"

namespace recal::cli {

/// A Kinect-class camera sees up to about 4.5 m, and the world frame is the bench's: a camera further than this
/// from the world origin is a slip (a pose typed in millimetres puts it at 1500 m) [m].
constexpr double kMaxCameraDistanceM = 10.0;
/// The workspace must hold at least this share of the reference's valid depth points; bench-moved registration
/// runs on them alone.
constexpr double kMinWorkspaceShare = 0.05;

/// The share of `frame`'s valid depth pixels whose points, placed in the world by T_world_camera, lie inside
/// `workspace`; 0 when the frame has no valid pixel.
double workspace_share(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_world_camera,
                       const AlignedBox& workspace);

/// The pose the frames of a recording whose calibration is `c` were captured at: its reference anchor's pose,
/// else T_world_camera (a calibration never recalibrated).
Eigen::Isometry3d capture_pose(const Calibration& c);

/// Throws recal::Error naming `file` when T_world_camera lies beyond kMaxCameraDistanceM of the world origin.
void check_camera_distance(const Eigen::Isometry3d& T_world_camera, const std::string& file);
/// Throws recal::Error naming `file` when `share` (workspace_share of the first frame of `recording`) is below
/// kMinWorkspaceShare.
void check_workspace_share(double share, const std::string& file, const std::string& recording);

}  // namespace recal::cli
