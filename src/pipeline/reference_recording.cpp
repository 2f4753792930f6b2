#include "recal/pipeline/reference_recording.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "model_bytes.hpp"
#include "recal/core/error.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/reference_model_file.hpp"

namespace recal {

namespace {

namespace fs = std::filesystem;

bool recommitted(const fs::path& calibration_file) {
  return !CalibrationStore(calibration_file).history().empty();
}

void check_inputs(const RecordingReader& recording, const std::optional<GivenCalibration>& given) {
  if (recording.frame_count() == 0) throw Error(recording.directory().string(), "the recording has no frames");
  if (given) check_same_camera(given->calibration, recording.calibration(), recording.directory().string());
}

// The first `max_frames` frame indices (at least one): the frames the median depth combines.
std::vector<int> reference_indices(const RecordingReader& recording, std::size_t max_frames) {
  const std::vector<int>& all = recording.frame_indices();
  const std::size_t n = std::min(all.size(), std::max<std::size_t>(1, max_frames));
  return {all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<Frame> read_reference_frames(const RecordingReader& recording, std::size_t max_frames) {
  std::vector<Frame> frames;
  for (int index : reference_indices(recording, max_frames)) frames.push_back(recording.read_frame(index));
  return frames;
}

Calibration anchor(const RecordingReader& recording, const std::optional<GivenCalibration>& given,
                   const std::string& first_frame_checksum, ReferenceCapture capture) {
  const fs::path own_file = recording.directory() / "calibration.json";
  const CalibrationSource own{&recording.calibration(), own_file.string(), recommitted(own_file)};
  std::optional<CalibrationSource> other;
  if (given) other = CalibrationSource{&given->calibration, given->file.string(), recommitted(given->file)};
  return anchored_calibration(own, other, first_frame_checksum, capture);
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;
  return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The saved model when it is intact and its key matches the inputs; else nullptr with `why` set. Errors of the
// inputs themselves (a disputed anchor) are thrown: they would stop a build too.
std::shared_ptr<const ReferenceModel> read_saved(const RecordingReader& recording,
                                                 const std::optional<GivenCalibration>& given,
                                                 const ReferenceOptions& options, const fs::path& model_file,
                                                 std::uint64_t frames_key, ReferenceCapture capture,
                                                 std::string& why) {
  std::error_code ec;
  if (!fs::exists(model_file, ec)) {
    why = "no saved model yet";
    return nullptr;
  }
  std::optional<SavedReferenceModel> saved;
  try {
    saved.emplace(model_file);
  } catch (const Error& e) {
    why = e.what();
    return nullptr;
  }
  if (saved->key().frames != frames_key) {
    why = "the reference frames changed";
    return nullptr;
  }
  // The frames are those the key names, so its first-frame checksum is theirs: anchoring needs no decoding.
  const Calibration anchored = anchor(recording, given, saved->key().first_frame_checksum, capture);
  if (saved->key().calibration != calibration_checksum(anchored)) {
    why = "the calibration changed";
    return nullptr;
  }
  if (saved->key().options != model_options_checksum(options, anchored)) {
    why = "the options that shape the model changed";
    return nullptr;
  }
  try {
    return saved->model(anchored, options);
  } catch (const Error& e) {
    why = e.what();
    return nullptr;
  }
}

}  // namespace

std::shared_ptr<const ReferenceModel> load_reference_model(const RecordingReader& recording,
                                                     const std::optional<GivenCalibration>& given,
                                                     const ReferenceOptions& options, std::size_t max_frames,
                                                     ReferenceCapture capture) {
  check_inputs(recording, given);
  const std::vector<Frame> frames = read_reference_frames(recording, max_frames);
  const Calibration anchored = anchor(recording, given, frame_checksum(frames.front()), capture);
  return std::make_shared<const ReferenceModel>(anchored, frames, options);
}

std::uint64_t reference_frames_checksum(const RecordingReader& recording, std::size_t max_frames) {
  std::uint64_t h = detail::checksum64("recal reference frames");
  std::string bytes;
  for (int index : reference_indices(recording, max_frames)) {
    const std::string name = frame_file_name(index);
    for (const char* folder : {"depth", "ir", "color"}) {
      const fs::path file = recording.directory() / folder / name;
      std::ifstream in(file, std::ios::binary | std::ios::ate);
      if (!in) continue;  // no such image: read_frame reports a missing depth image
      bytes.assign(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)), '\0');
      in.seekg(0);
      in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      h = detail::checksum64(std::string(folder) + "/" + name, h);
      h = detail::checksum64(bytes, h);
    }
  }
  return h;
}

ReferenceModelLoad load_or_build_reference_model(const RecordingReader& recording,
                                                 const std::optional<GivenCalibration>& given,
                                                 const ReferenceOptions& options, const fs::path& model_file,
                                                 std::size_t max_frames, ReferenceCapture capture, SaveBuilt save) {
  check_inputs(recording, given);
  if (same_file(model_file, recording.directory() / "calibration.json") ||
      (given && same_file(model_file, given->file))) {
    throw Error(model_file.string(), "is a calibration file: a saved reference model must not replace it",
                ErrorKind::kUsage);
  }
  const auto start = std::chrono::steady_clock::now();
  ReferenceModelLoad out;
  out.provenance.file = model_file;
  const std::uint64_t frames_key = reference_frames_checksum(recording, max_frames);
  out.model = read_saved(recording, given, options, model_file, frames_key, capture, out.provenance.rebuilt_because);
  if (out.model) {
    out.provenance.loaded = true;
    out.provenance.ms = ms_since(start);
    return out;
  }
  const std::vector<Frame> frames = read_reference_frames(recording, max_frames);
  ReferenceModelKey key;
  key.frames = frames_key;
  key.first_frame_checksum = frame_checksum(frames.front());
  const Calibration anchored = anchor(recording, given, key.first_frame_checksum, capture);
  key.calibration = calibration_checksum(anchored);
  key.options = model_options_checksum(options, anchored);
  out.model = std::make_shared<const ReferenceModel>(anchored, frames, options);
  out.unsaved = key;
  if (save == SaveBuilt::kNow) save_built_model(out);
  out.provenance.ms = ms_since(start);
  return out;
}

void save_built_model(ReferenceModelLoad& load) {
  if (!load.unsaved) return;
  try {
    save_reference_model(load.provenance.file, *load.model, *load.unsaved);
  } catch (const Error& e) {
    load.provenance.save_error = e.what();
  }
  load.unsaved.reset();
}

std::string ModelProvenance::describe() const {
  std::ostringstream s;
  s << std::fixed << std::setprecision(0);
  if (loaded) {
    s << "loaded from " << file.string() << " (" << ms << " ms)";
    return s.str();
  }
  s << "built in " << ms << " ms (" << rebuilt_because << ")";
  if (save_error.empty()) {
    s << ", saved to " << file.string();
  } else {
    s << "; not saved: " << save_error;
  }
  return s.str();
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
