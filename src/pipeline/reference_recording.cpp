#include "recal/pipeline/reference_recording.hpp"

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {

std::unique_ptr<ReferenceModel> load_reference_model(const RecordingReader& recording,
                                                     const std::optional<Calibration>& calibration,
                                                     const ReferenceOptions& options, std::size_t max_frames) {
  if (recording.frame_count() == 0) throw Error(recording.directory().string(), "the recording has no frames");
  const Calibration& used = calibration ? *calibration : recording.calibration();
  if (calibration) check_same_camera(*calibration, recording.calibration(), recording.directory().string());
  std::vector<Frame> frames;
  for (int index : recording.frame_indices()) {
    if (frames.size() >= std::max<std::size_t>(1, max_frames)) break;
    frames.push_back(recording.read_frame(index));
  }
  return std::make_unique<ReferenceModel>(used, frames, options);
}

void check_same_camera(const Calibration& reference, const Calibration& current, const std::string& current_name) {
  if (reference.camera != current.camera) {
    throw Error(current_name, "its camera (size, focal lengths, principal point or distortion) differs from the "
                              "reference's: frames of different cameras cannot be compared");
  }
  if (reference.depth_scale_m != current.depth_scale_m) {
    throw Error(current_name, "its depth_scale_m differs from the reference's");
  }
}

Calibration updated_calibration(const Calibration& reference, const Eigen::Isometry3d& T_world_camera) {
  Calibration updated = reference;
  updated.T_world_camera = T_world_camera;
  // Re-orthonormalise: a pose composed in double stays rigid to ~1e-15, far inside the 1e-6 the file requires,
  // but a long chain of recalibrations must never drift out of it.
  updated.T_world_camera.linear() = nearest_rotation(T_world_camera.linear());
  return updated;
}

}  // namespace recal
