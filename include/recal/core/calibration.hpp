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

  /// True when `raw` (a depth pixel) is a measurement: not an invalid code and inside depth_range_m.
  bool is_valid_depth(std::uint16_t raw) const;
  /// Throws recal::Error naming `context` for any value that cannot be used.
  void validate(const std::string& context) const;
};

}  // namespace recal
