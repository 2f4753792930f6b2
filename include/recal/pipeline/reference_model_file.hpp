#pragma once
// A reference model saved to disk beside its calibration (docs/FORMATS.md, "Saved reference model"), so that a
// one-shot recalibration reads it back instead of building it again from the reference frames.
//
// A saved model is a cache, never a source of truth: its key says what it was built from (the reference frames'
// files as they are on disk, the anchored calibration, the options that shape a model), and it is used only when
// every part of the key equals the inputs at hand and both checksums hold; anything else means build it again.
// What comes back is the model a build gives, bit for bit, in everything a recalibration or the monitor reads.
//
// Thread-safety: plain functions and an immutable SavedReferenceModel; writing one file from several processes at
// once is safe (write_file_atomically: the last one wins, a reader never sees a mix).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "recal/core/calibration.hpp"
#include "recal/pipeline/reference_model.hpp"

namespace recal {

/// The version of the saved-model format this build reads and writes; a file of another version is rebuilt.
inline constexpr std::uint32_t kReferenceModelFileVersion = 2;

/// What a saved model was built from.
struct ReferenceModelKey {
  std::uint64_t frames = 0;       ///< reference_frames_checksum(): the reference frames' image files, as bytes
  std::uint64_t calibration = 0;  ///< calibration_checksum() of the anchored calibration the model was built with
  std::uint64_t options = 0;      ///< model_options_checksum(): the ReferenceOptions that shape a model
  /// frame_checksum() of the first reference frame: the anchor of the calibration (calibration_lineage.hpp) needs
  /// it, and a load must not decode the frames to get it. Trusted only when `frames` matches.
  std::string first_frame_checksum;

  bool operator==(const ReferenceModelKey& other) const {
    return frames == other.frames && calibration == other.calibration && options == other.options &&
           first_frame_checksum == other.first_frame_checksum;
  }
  bool operator!=(const ReferenceModelKey& other) const { return !(*this == other); }
};

/// Checksum of every field of a calibration (calibration.json's content, so any change of the file that matters).
std::uint64_t calibration_checksum(const Calibration& calibration);
/// Checksum of the settings that shape a model for `calibration`: the coarse detectors (coarse_keypoint_options:
/// detector specs, keypoint image, lifting), normals, patches and the workspace margin. Thread counts are left
/// out: the model does not depend on them.
std::uint64_t model_options_checksum(const ReferenceOptions& options, const Calibration& calibration);

/// Where the saved model of `calibration_file` lives: beside it, its extension replaced by ".refmodel"
/// (cell.json -> cell.refmodel); never the calibration file itself.
std::filesystem::path saved_model_path(const std::filesystem::path& calibration_file);

/// Writes `model` with `key` to `file` atomically (io/atomic_file.hpp). Throws recal::Error naming the file when it
/// cannot be written.
void save_reference_model(const std::filesystem::path& file, const ReferenceModel& model,
                          const ReferenceModelKey& key);

/// A saved model file, read and checked up to its key.
class SavedReferenceModel {
 public:
  /// Reads `file` and checks its signature, version and key checksum. Throws recal::Error naming the file when it
  /// cannot be read, is no saved model, is of another version or is damaged.
  explicit SavedReferenceModel(const std::filesystem::path& file);

  const ReferenceModelKey& key() const { return key_; }
  std::uint32_t version() const { return version_; }

  /// The model, for the `calibration` and `options` the key was checked against (the caller compares key() with
  /// its inputs first). Checks the body's checksum; throws recal::Error naming the file when it is damaged or
  /// does not fit them (another number of detectors, another image size).
  std::shared_ptr<const ReferenceModel> model(const Calibration& calibration, const ReferenceOptions& options) const;

 private:
  std::filesystem::path file_;
  std::uint64_t size_ = 0;            ///< [bytes] of the file when it was opened
  std::shared_ptr<const int> fd_;     ///< the file, open for reading while this lives
  std::uint64_t body_offset_ = 0;
  std::uint32_t version_ = 0;
  ReferenceModelKey key_;
};

}  // namespace recal
