#pragma once
// The extrinsic calibration of one depth + IR camera in its work cell: what calibration.json holds (recording
// format v1, see docs/FORMATS.md) and what recal re-estimates.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/box.hpp"
#include "recal/core/depth_noise.hpp"
#include "recal/core/intrinsics.hpp"

namespace recal {

/// The pose the reference frames were captured at, and which frames those are (calibration.json "reference").
/// Every recalibration composes from this pose, never from Calibration::T_world_camera: once a recalibration has
/// been written the two differ, and composing the same motion onto an already recalibrated pose counts it twice.
struct ReferenceAnchor {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< the reference camera's pose at capture
  std::string frame_checksum;  ///< frame_checksum() of the reference recording's first frame (core/frame.hpp)
};

/// What produced a recalibrated T_world_camera (calibration.json "recalibration"); absent for a calibration that
/// was set by hand or imported.
struct RecalibrationRecord {
  std::string reference_recording;      ///< the reference recording's directory, as it was given
  std::string current_recording;        ///< the recording that held the current frame, as it was given
  int current_frame = 0;                ///< the current frame's index in it
  std::string current_frame_checksum;   ///< frame_checksum() of the current frame
  /// The motion found, from the anchor's camera to the current one: T_world_camera = anchor * T_reference_current.
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
  bool reference_recaptured = false;    ///< the user stated the reference was re-captured: the anchor was replaced
};

/// The accuracy a work cell needs of its calibration (calibration.json "tolerance"): a recalibration is accepted
/// only when the 95 % bound of its pose uncertainty at the workspace is within it in every direction.
struct PoseTolerance {
  double translation_m = 0.001;  ///< [m] of the workspace's displacement
  double rotation_deg = 0.05;    ///< [deg]
};

/// The names robotics stacks give the two frames of T_world_camera (calibration.json "parent_frame", "child_frame"):
/// the transform `recal export` writes goes from the parent (the world, e.g. a robot's base) to the child (the
/// camera's optical frame: x right, y down, z forward, as REP 103's "_optical" frames), the convention of ROS tf2.
constexpr const char* kDefaultParentFrame = "world";
constexpr const char* kDefaultChildFrame = "camera_depth_optical_frame";

/// Whether `name` can be a ROS frame name: letters, digits, '_' and '/' separating non-empty parts, starting with a
/// letter or '_' (tf2 frame ids have no leading '/'). The names are written into launch files, URDF and YAML as they
/// are, so nothing else is accepted.
bool is_frame_name(const std::string& name);

struct Calibration {
  Intrinsics camera;
  double depth_scale_m = 0.001;                              ///< metres per raw depth unit
  std::vector<std::uint16_t> invalid_depth_values{0, 65535};  ///< raw codes meaning "no measurement"
  /// Sensor range [m]; raw values outside it are invalid too. Kinect v2: 0.5 - 4.5 m.
  std::optional<std::pair<double, double>> depth_range_m;
  /// Axial depth noise of the sensor; time-of-flight (Kinect v2) unless the calibration says otherwise.
  DepthNoiseModel depth_noise;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::optional<AlignedBox> workspace_world;  ///< the bench region in the world frame [m]
  std::optional<std::string> keypoint_detector;  ///< chosen by `recal experiment select-detector`, used by recalibrate
  std::optional<PoseTolerance> tolerance;        ///< absent: PoseTolerance's defaults
  /// Absent: T_world_camera is the pose the reference frames were captured at (a calibration never recalibrated).
  std::optional<ReferenceAnchor> reference;
  std::optional<RecalibrationRecord> recalibration;
  std::optional<std::string> parent_frame;  ///< absent: kDefaultParentFrame
  std::optional<std::string> child_frame;   ///< absent: kDefaultChildFrame

  /// parent_frame, or kDefaultParentFrame when absent.
  std::string parent_frame_name() const { return parent_frame.value_or(kDefaultParentFrame); }
  /// child_frame, or kDefaultChildFrame when absent.
  std::string child_frame_name() const { return child_frame.value_or(kDefaultChildFrame); }

  /// True when `raw` (a depth pixel) is a measurement: not an invalid code and inside depth_range_m.
  bool is_valid_depth(std::uint16_t raw) const;
  /// Throws recal::Error naming `context` for any value that cannot be used.
  void validate(const std::string& context) const;
};

}  // namespace recal
