#pragma once
// Pieces shared by the dataset importers (internal to recal_io).

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"

namespace recal::io_detail {

/// Builds a recording in a temporary directory beside `output` (".<name>.importing.<pid>.<n>") and moves it into
/// place on commit(); an import that fails leaves nothing behind.
///
/// An import that is killed cannot clean up after itself: SIGKILL, the OOM killer, a power cut or a container stop
/// run no code, and removing a folder tree is not async-signal-safe in a handler for the signals that can be
/// caught. So every import holds an advisory lock (flock) on its staging directory, which the kernel drops when the
/// process ends however it ends, and the next import into the same parent directory removes the staging
/// directories nobody holds any more (stale_removed()).
class StagedOutput {
 public:
  explicit StagedOutput(const std::filesystem::path& output);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  void commit();
  /// Staging directories of interrupted imports that the constructor removed.
  const std::vector<std::filesystem::path>& stale_removed() const { return stale_removed_; }

 private:
  std::filesystem::path output_, staging_;
  int lock_fd_ = -1;  ///< the staging directory, opened and locked for the life of the import
  bool committed_ = false;
  std::vector<std::filesystem::path> stale_removed_;
};

/// Camera-to-world matrices from datasets are written with few digits; they are made exactly rigid here.
/// A rotation further than kMaxRepair from orthonormal is not a rotation and is rejected naming `context`.
class PoseRepair {
 public:
  static constexpr double kMaxRepair = 1e-2;

  Eigen::Isometry3d operator()(const Eigen::Matrix4d& M, const std::string& context);
  /// A note such as "re-orthonormalised 25 rotations (largest |R^T R - I| was 1.6e-04)", or empty.
  std::string note() const;

 private:
  std::size_t repaired_ = 0;
  double largest_error_ = 0;
};

/// Pose from TUM's "tx ty tz qx qy qz qw" (the quaternion normalised; a zero quaternion is an error).
Eigen::Isometry3d pose_from_tum(const double values[7], const std::string& context);

/// The whitespace-separated numbers of a text file's lines; '#' starts a comment. Errors name the file and line.
struct NumberLine {
  std::size_t line = 0;
  std::vector<std::string> tokens;
};
std::vector<NumberLine> read_table(const std::filesystem::path& file);
double to_number(const std::string& token, const std::filesystem::path& file, std::size_t line);

/// Every number in a text file, in order (whitespace separated, '#' comments).
std::vector<double> read_numbers(const std::filesystem::path& file);

/// A distortion-free pinhole camera.
Intrinsics pinhole(int width, int height, double f, double cx, double cy);

/// Makes the first frame's truth the recording's T_world_camera, and says so in the notes.
void anchor_to_first_truth(Calibration& calibration, const GroundTruth& truth, ImportResult& result,
                           const std::string& what = "ground truth");

/// Records where the recording came from in the truth's scenario, writes ground_truth.json when a frame has
/// truth, and fills the counts of `result`.
void finish_import(RecordingWriter& writer, GroundTruth& truth, ImportResult& result, const char* source,
                   const std::filesystem::path& input, const nlohmann::json& source_frames, std::size_t frames);

/// A 3x3 camera matrix K as 9 numbers in a text file (row-major), validated: zero skew, last row 0 0 1.
Intrinsics read_camera_matrix_text(const std::filesystem::path& file, int width, int height);
/// Intrinsics from K, validated: zero skew, last row 0 0 1, positive focal lengths.
Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K, int width, int height, const std::string& context);

/// The common tail of every importer: options.intrinsics replaces the camera (same size required).
void apply_intrinsics_override(Calibration& calibration, const ImportOptions& options, ImportResult& result);

/// A depth image of a dataset after its first: 16-bit and of the first one's size (a recording has one camera).
/// Errors name `file`.
DepthImage read_next_depth(const std::filesystem::path& file, const DepthImage& first);

/// Frames the options allow from `available`.
std::size_t frame_limit(std::size_t available, const ImportOptions& options);

/// Each importer: reads `input`, writes a recording into `output` (an empty staging directory).
ImportResult import_tum(const std::filesystem::path& input, const std::filesystem::path& output,
                        const ImportOptions& options);
ImportResult import_tum_pair(const std::filesystem::path& input, const std::filesystem::path& output,
                             const ImportOptions& options);
ImportResult import_seven_scenes(const std::filesystem::path& input, const std::filesystem::path& output,
                                 const ImportOptions& options);
ImportResult import_redwood(const std::filesystem::path& input, const std::filesystem::path& output,
                            const ImportOptions& options);
ImportResult import_azure_mkv(const std::filesystem::path& input, const std::filesystem::path& output,
                              const ImportOptions& options);

/// Where 7-Scenes frames live: `input` itself or its one subfolder holding frame-*.depth.png; empty if neither.
std::filesystem::path seven_scenes_frame_folder(const std::filesystem::path& input);

}  // namespace recal::io_detail
