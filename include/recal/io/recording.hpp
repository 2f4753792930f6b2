#pragma once
// Recording format v1 (docs/FORMATS.md): a directory with calibration.json, depth/NNNNNN.png (16-bit),
// optional ir/NNNNNN.png (16-bit) and color/NNNNNN.png (8-bit), optional ground_truth.json, optional
// timestamps.csv ("index,timestamp_s" per frame, seconds) and masks/NNNNNN.png (8-bit, 255 = set).
//
// Readers validate everything they read and throw recal::Error naming the file and the problem: a missing
// calibration, a PNG that is not 16-bit, an IR image whose size differs from the depth image, a calibration whose
// size differs from the frames. A RecordingReader is const-safe: several threads may read frames at once.

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"

namespace recal {

/// What ground_truth.json says about one frame.
struct FrameTruth {
  int index = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> T_world_bench;  ///< where the workbench was (simulator)
  std::optional<std::string> people_mask;          ///< mask PNG relative to the recording, 255 = a person
};

struct GroundTruth {
  std::vector<FrameTruth> frames;
  nlohmann::json scenario = nlohmann::json::object();  ///< free-form facts: scenario name, seed, motion, ...

  /// The truth for frame `index`, or nullptr.
  const FrameTruth* find(int index) const;
};

GroundTruth read_ground_truth(const std::filesystem::path& file);
/// Atomic: written to a temporary file in the same directory, flushed, renamed.
void write_ground_truth(const std::filesystem::path& file, const GroundTruth& truth);

/// What a reader of a recording that is still being written finds of one frame (RecordingReader::frame_status).
struct FrameStatus {
  bool complete = true;     ///< every image of the frame is there and ends as a complete file
  bool missing_ir = false;  ///< the IR image was expected and is not there (yet)
  std::string reason;       ///< why the frame is not complete, naming the file; empty when it is
};

/// Thread-safety: the const members may run from many threads at once (each read opens its own files);
/// refresh() changes the frame list and needs the reader to itself.
class RecordingReader {
 public:
  /// Opens a recording directory: reads and validates calibration.json and lists the depth frames.
  explicit RecordingReader(const std::filesystem::path& directory);
  /// The same for a folder written by another program, which may have no calibration.json: `fallback` (the camera
  /// that writes it, e.g. the reference recording's) is used then, and own_calibration() is false.
  RecordingReader(const std::filesystem::path& directory, const Calibration& fallback);

  const std::filesystem::path& directory() const { return directory_; }
  const Calibration& calibration() const { return calibration_; }
  /// False when the calibration is the fallback given to the constructor.
  bool own_calibration() const { return own_calibration_; }
  /// Frame indices present in depth/, ascending.
  const std::vector<int>& frame_indices() const { return indices_; }
  std::size_t frame_count() const { return indices_.size(); }
  bool has_ir() const { return has_ir_; }
  bool has_color() const { return has_color_; }

  /// Reads frame `index` (not a position: the number in the file name). Throws recal::Error for a missing or bad
  /// file. IR and colour are loaded when present.
  Frame read_frame(int index) const;
  /// ground_truth.json if the recording has one.
  std::optional<GroundTruth> ground_truth() const;

  /// Lists depth/ again (for a recording that grows while it is read); returns the number of new frames.
  std::size_t refresh();
  /// For a recording that a writer is still filling: whether frame `index` is completely written, read_frame's
  /// images each ending as a complete file (unfinished_image in image_io.hpp: a depth PNG caught half written) and,
  /// with `expect_ir`, its IR image there (a writer that puts depth first). A frame cut short for good looks the
  /// same: a caller waits a bounded time, then skips it. Reads the files, decodes nothing; damage of another kind is
  /// left for read_frame to report.
  FrameStatus frame_status(int index, bool expect_ir) const;

 private:
  std::filesystem::path directory_;
  Calibration calibration_;
  std::vector<int> indices_;
  bool has_ir_ = false;
  bool has_color_ = false;
  bool own_calibration_ = true;
  std::map<int, double> timestamps_;  ///< [s] from timestamps.csv

  void open(const Calibration* fallback);
};

/// Thread-safety: the writer appends to the recording (frame indices, timestamps.csv): one writer per recording,
/// used from one thread at a time.
class RecordingWriter {
 public:
  /// Creates `directory` (and depth/, ir/, color/ as frames need them) and writes calibration.json.
  RecordingWriter(const std::filesystem::path& directory, const Calibration& calibration);

  /// Writes the frame's images as <index>.png (IR and colour before depth, each file replaced atomically, so a
  /// reader of a growing recording never sees a partial frame); sizes must match the calibration. A non-zero
  /// timestamp_s is recorded in timestamps.csv.
  void write_frame(const Frame& frame);
  /// Writes a mask (255 = set) as masks/<index>.png and returns its path relative to the recording.
  std::string write_mask(int index, const GrayImage& mask);
  void write_ground_truth(const GroundTruth& truth);

  const std::filesystem::path& directory() const { return directory_; }

 private:
  std::filesystem::path directory_;
  Calibration calibration_;
  std::map<int, double> timestamps_;
};

/// File name of frame `index` inside depth/, ir/, color/ or masks/: six digits and ".png".
std::string frame_file_name(int index);

}  // namespace recal
