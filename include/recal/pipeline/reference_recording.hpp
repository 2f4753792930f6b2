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
#include "recal/pipeline/reference_model_file.hpp"

namespace recal {

/// Reference frames a model combines unless told otherwise (the median of five drops a person who walked through
/// two of them).
inline constexpr std::size_t kDefaultReferenceFrames = 5;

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
                                                     const ReferenceOptions& options,
                                                     std::size_t max_frames = kDefaultReferenceFrames,
                                                     ReferenceCapture capture = ReferenceCapture::kRecorded);

/// How load_or_build_reference_model came by its model.
struct ModelProvenance {
  bool loaded = false;          ///< read from `file`; false: built from the reference frames
  std::filesystem::path file;   ///< the saved model beside the calibration
  double ms = 0;                ///< reading or building (and saving) it [ms]
  /// Why a saved model was not used: none saved yet, what changed (reference frames, calibration, options), or
  /// the damage found; empty when loaded.
  std::string rebuilt_because;
  std::string save_error;       ///< built, but `file` could not be written (the model itself is good)

  /// One line for people: "loaded from FILE (12 ms)", "built in 250 ms (REASON), saved to FILE", ...
  std::string describe() const;
};

struct ReferenceModelLoad {
  std::shared_ptr<const ReferenceModel> model;
  ModelProvenance provenance;
  std::optional<ReferenceModelKey> unsaved;  ///< built with SaveBuilt::kLater: what save_built_model() writes
};

/// When a model that had to be built is saved: at once, or by save_built_model() once the caller has checked the
/// rest of its input (a command that fails for bad input leaves no file behind).
enum class SaveBuilt { kNow, kLater };

/// As load_reference_model, through a saved model at `model_file` (reference_model_file.hpp): read back when its
/// key matches the reference frames' files, the anchored calibration and `options`, else built and saved there.
/// A saved model that is stale or damaged is never used and never an error: it is built again and replaced. A
/// failed save is reported in the provenance, not thrown. Throws recal::Error for what load_reference_model
/// throws for, and (kUsage) when `model_file` is a calibration file of this load.
ReferenceModelLoad load_or_build_reference_model(const RecordingReader& recording,
                                                 const std::optional<GivenCalibration>& given,
                                                 const ReferenceOptions& options,
                                                 const std::filesystem::path& model_file,
                                                 std::size_t max_frames = kDefaultReferenceFrames,
                                                 ReferenceCapture capture = ReferenceCapture::kRecorded,
                                                 SaveBuilt save = SaveBuilt::kNow);

/// Saves a model load_or_build_reference_model built with SaveBuilt::kLater (nothing when it was loaded or is
/// saved already). A failure goes to provenance.save_error, as in load_or_build_reference_model.
void save_built_model(ReferenceModelLoad& load);

/// Checksum of the image files (depth, IR, colour) of the first `max_frames` frames of `recording`, as bytes on
/// disk: what identifies the reference frames without decoding them.
std::uint64_t reference_frames_checksum(const RecordingReader& recording, std::size_t max_frames);

/// Throws recal::Error naming `current_name` unless the two calibrations describe the same camera and depth
/// encoding (size, intrinsics, distortion, depth scale): a frame of another camera cannot be compared.
void check_same_camera(const Calibration& reference, const Calibration& current, const std::string& current_name);

}  // namespace recal
