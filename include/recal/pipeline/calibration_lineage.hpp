#pragma once
// Which pose a recalibration composes from, so that a calibration never drifts.
//
// A recalibration finds the motion T_reference_current of the camera since the reference frames were captured and
// writes T_world_current = T_world_reference * T_reference_current. T_world_reference must be the pose the
// reference frames were captured at. Once a recalibration has been written, the calibration's T_world_camera is
// the recalibrated pose and no longer that one; composing from it again would add the same motion on every run.
// So every calibration recal writes carries the capture pose with a checksum of the reference frames
// (Calibration::reference), every recalibration composes from it, and a calibration whose capture pose disagrees
// with the reference recording is refused, unless the user states that the reference was re-captured.

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "recal/core/calibration.hpp"

namespace recal {

/// One calibration file and what is known about its past.
struct CalibrationSource {
  const Calibration* calibration = nullptr;
  std::string file;          ///< named in messages
  bool recommitted = false;  ///< a calibration store has replaced it before (calibration_history/ beside it)
};

enum class ReferenceCapture {
  kRecorded,    ///< the reference frames are those the calibration's anchor names (checked by their checksum)
  kRecaptured,  ///< the user states they were captured at the calibration's T_world_camera: the anchor moves there
};

/// The calibration a reference model is built with: the fields of `given` (or of the recording's own calibration
/// when there is none), T_world_camera set to the pose the reference frames were captured at, and `reference`
/// recording that pose with `first_frame_checksum` (frame_checksum() of the reference recording's first frame).
///
/// The capture pose is a calibration's reference.T_world_camera when its anchor names these frames, and its
/// T_world_camera when it has no anchor and was never replaced by a recalibration. Throws recal::Error (kBadInput)
/// naming the file when the pose cannot be known (an anchor naming other frames; a file a recalibration replaced
/// without recording an anchor) or when `given` and the recording disagree about it, unless `capture` is
/// kRecaptured.
Calibration anchored_calibration(const CalibrationSource& recording, const std::optional<CalibrationSource>& given,
                                 const std::string& first_frame_checksum,
                                 ReferenceCapture capture = ReferenceCapture::kRecorded);

/// The calibration after an accepted recalibration: the fields and anchor of `anchored` (from
/// anchored_calibration), T_world_camera = `T_world_camera` (re-orthonormalised), and `record` with its
/// T_reference_current set to the motion from the anchor. A pure function of its inputs: the same recalibration
/// gives the same calibration, bit for bit.
Calibration updated_calibration(const Calibration& anchored, const Eigen::Isometry3d& T_world_camera,
                                RecalibrationRecord record);

}  // namespace recal
