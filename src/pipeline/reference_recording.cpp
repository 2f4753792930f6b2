#include "recal/pipeline/reference_recording.hpp"

#include "recal/core/error.hpp"
#include "recal/pipeline/calibration_store.hpp"

namespace recal {

namespace {

bool recommitted(const std::filesystem::path& calibration_file) {
  return !CalibrationStore(calibration_file).history().empty();
}

}  // namespace

std::shared_ptr<const ReferenceModel> load_reference_model(const RecordingReader& recording,
                                                     const std::optional<GivenCalibration>& given,
                                                     const ReferenceOptions& options, std::size_t max_frames,
                                                     ReferenceCapture capture) {
  if (recording.frame_count() == 0) throw Error(recording.directory().string(), "the recording has no frames");
  if (given) check_same_camera(given->calibration, recording.calibration(), recording.directory().string());
  std::vector<Frame> frames;
  for (int index : recording.frame_indices()) {
    if (frames.size() >= std::max<std::size_t>(1, max_frames)) break;
    frames.push_back(recording.read_frame(index));
  }
  const std::filesystem::path own_file = recording.directory() / "calibration.json";
  const CalibrationSource own{&recording.calibration(), own_file.string(), recommitted(own_file)};
  std::optional<CalibrationSource> other;
  if (given) other = CalibrationSource{&given->calibration, given->file.string(), recommitted(given->file)};
  const Calibration anchored = anchored_calibration(own, other, frame_checksum(frames.front()), capture);
  return std::make_shared<const ReferenceModel>(anchored, frames, options);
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

}  // namespace recal
