#pragma once
// Building the pipeline's inputs from recordings on disk (recording format v1).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "recal/core/calibration.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/reference_model.hpp"

namespace recal {

/// A calibration file given instead of a recording's own calibration.json.
struct GivenCalibration {
  Calibration calibration;
  std::filesystem::path file;
};

/// The reference model of a recording: its first `max_frames` frames (the median depth drops people who walked
/// through), with `given`'s calibration instead of the recording's own when there is one, anchored at the pose the
/// reference frames were captured at (calibration_lineage.hpp: the model's calibration().T_world_camera is that
/// pose, and calibration().reference records it). Throws recal::Error naming the file for an empty recording, a
/// given calibration of another camera, or a capture pose that cannot be known or is disputed. Shared, so the
/// recalibrators and monitors built on it keep it alive.
std::shared_ptr<const ReferenceModel> load_reference_model(const RecordingReader& recording,
                                                     const std::optional<GivenCalibration>& given,
                                                     const ReferenceOptions& options, std::size_t max_frames = 5,
                                                     ReferenceCapture capture = ReferenceCapture::kRecorded);

/// Throws recal::Error naming `current_name` unless the two calibrations describe the same camera and depth
/// encoding (size, intrinsics, distortion, depth scale): a frame of another camera cannot be compared.
void check_same_camera(const Calibration& reference, const Calibration& current, const std::string& current_name);

}  // namespace recal
