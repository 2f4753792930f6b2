#pragma once
// Building the pipeline's inputs from recordings on disk (recording format v1).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "recal/core/calibration.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/reference_model.hpp"

namespace recal {

/// The reference model of a recording: its first `max_frames` frames (the median depth drops people who walked
/// through), with `calibration` instead of the recording's own when given. Throws recal::Error naming the
/// recording for an empty one.
std::unique_ptr<ReferenceModel> load_reference_model(const RecordingReader& recording,
                                                     const std::optional<Calibration>& calibration,
                                                     const ReferenceOptions& options, std::size_t max_frames = 5);

/// Throws recal::Error naming `current_name` unless the two calibrations describe the same camera and depth
/// encoding (size, intrinsics, distortion, depth scale): a frame of another camera cannot be compared.
void check_same_camera(const Calibration& reference, const Calibration& current, const std::string& current_name);

/// The calibration after an accepted recalibration: the reference's, with the new T_world_camera.
Calibration updated_calibration(const Calibration& reference, const Eigen::Isometry3d& T_world_camera);

}  // namespace recal
