#include "import_common.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "file_bytes.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/image_io.hpp"
#include "scalar_codec.hpp"

namespace recal::io_detail {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kStagingMarker = ".importing.";

// The process id in a staging directory's name ".<name>.importing.<pid>.<n>", or 0 for any other name.
long staging_owner(const std::string& name) {
  const std::size_t marker = name.rfind(kStagingMarker);
  if (name.empty() || name[0] != '.' || marker == std::string::npos || marker == 0) return 0;
  const std::string rest = name.substr(marker + kStagingMarker.size());
  const std::size_t dot = rest.find('.');
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() < 10 && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (dot == std::string::npos || !digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) return 0;
  return std::stol(rest.substr(0, dot));
}

// Opens `directory` and takes its advisory lock without waiting; -1 when another import holds it (or it is gone).
int lock_directory(const fs::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Removes the staging directories in `parent` that no running import holds. A directory whose lock is free is
// still skipped while it is empty and its owner runs: the owner creates it a moment before it takes the lock, and
// writes into it only after.
std::vector<fs::path> remove_stale_staging(const fs::path& parent) {
  std::vector<fs::path> candidates, removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    if (staging_owner(entry.path().filename().string()) != 0 && entry.is_directory(ec)) {
      candidates.push_back(entry.path());
    }
  }
  for (const fs::path& directory : candidates) {
    const int fd = lock_directory(directory);
    if (fd < 0) continue;
    const long owner = staging_owner(directory.filename().string());
    const bool owner_gone = ::kill(static_cast<pid_t>(owner), 0) != 0 && errno == ESRCH;
    if (!fs::is_empty(directory, ec) || owner_gone) {
      fs::remove_all(directory, ec);
      if (!ec) removed.push_back(directory);
    }
    ::close(fd);
  }
  return removed;
}

}  // namespace

StagedOutput::StagedOutput(const fs::path& output) : output_(output) {
  std::error_code ec;
  if (fs::exists(output_, ec)) {
    if (!fs::is_directory(output_, ec) || !fs::is_empty(output_, ec)) {
      throw Error(output_.string(), "output already exists and is not an empty directory", ErrorKind::kUsage);
    }
  }
  static std::atomic<unsigned> counter{0};
  const fs::path parent = output_.has_parent_path() ? output_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  stale_removed_ = remove_stale_staging(parent);
  staging_ = parent / ("." + output_.filename().string() + std::string(kStagingMarker) + std::to_string(::getpid()) +
                       "." + std::to_string(counter++));
  if (!fs::create_directory(staging_, ec) || ec) {
    throw Error(staging_.string(), "cannot create the staging directory: " + ec.message(), ErrorKind::kRuntime);
  }
  lock_fd_ = lock_directory(staging_);
  if (lock_fd_ < 0) {
    const std::string reason = std::strerror(errno);
    fs::remove_all(staging_, ec);
    throw Error(staging_.string(), "cannot lock the staging directory: " + reason, ErrorKind::kRuntime);
  }
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void StagedOutput::commit() {
  std::error_code ec;
  if (fs::exists(output_, ec)) fs::remove(output_, ec);  // the empty directory checked in the constructor
  fs::rename(staging_, output_, ec);
  if (ec) throw Error(output_.string(), "cannot move the imported recording into place: " + ec.message(),
                      ErrorKind::kRuntime);
  committed_ = true;
}

Eigen::Isometry3d PoseRepair::operator()(const Eigen::Matrix4d& M, const std::string& context) {
  if (!M.allFinite()) throw Error(context, "pose has a NaN or infinite entry");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw Error(context, "pose's last row is not 0 0 0 1");
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > kMaxRepair || R.determinant() <= 0) {
    throw Error(context, "pose is not a rotation (|R^T R - I| = " + std::to_string(error) + ", det R = " +
                             std::to_string(R.determinant()) + ")");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = M.topRightCorner<3, 1>();
  if (is_rigid(M)) {
    T.linear() = R;
  } else {
    T.linear() = nearest_rotation(R);
    ++repaired_;
    largest_error_ = std::max(largest_error_, error);
  }
  return T;
}

std::string PoseRepair::note() const {
  if (repaired_ == 0) return "";
  char buffer[160];
  std::snprintf(buffer, sizeof buffer,
                "re-orthonormalised %zu rotation%s with recal::nearest_rotation (largest |R^T R - I| was %.1e)",
                repaired_, repaired_ == 1 ? "" : "s", largest_error_);
  return buffer;
}

Eigen::Isometry3d pose_from_tum(const double v[7], const std::string& context) {
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(v[i])) throw Error(context, "pose has a NaN or infinite value");
  }
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // file order qx qy qz qw; Eigen's constructor takes w first
  if (q.norm() < 0.5 || q.norm() > 1.5) {
    throw Error(context, "pose quaternion has norm " + std::to_string(q.norm()) + ", expected 1");
  }
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

std::vector<NumberLine> read_table(const fs::path& file) {
  const std::string text = read_file_bytes(file);
  if (text.find('\0') != std::string::npos) throw Error(file.string(), "binary data where text was expected");
  std::vector<NumberLine> lines;
  std::size_t number = 0;
  std::vector<std::string_view> tokens;
  for_each_line(text, [&](const std::string& line) {
    ++number;
    const std::string content = line.substr(0, line.find('#'));
    split_tokens(content, tokens);
    if (tokens.empty()) return;
    NumberLine entry;
    entry.line = number;
    for (std::string_view t : tokens) entry.tokens.emplace_back(t);
    lines.push_back(std::move(entry));
  });
  return lines;
}

double to_number(const std::string& token, const fs::path& file, std::size_t line) {
  double value = 0;
  if (!parse_scalar(token, Scalar::kFloat64, value) || !std::isfinite(value)) {
    throw Error(file.string(), "line " + std::to_string(line) + ": \"" + token + "\" is not a finite number");
  }
  return value;
}

Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K, int width, int height, const std::string& context) {
  if (!K.allFinite()) throw Error(context, "camera matrix has a NaN or infinite entry");
  if (K(0, 1) != 0 || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    throw Error(context, "camera matrix must be [fx 0 cx; 0 fy cy; 0 0 1] (recal's camera model has no skew)");
  }
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = K(0, 0);
  k.fy = K(1, 1);
  k.cx = K(0, 2);
  k.cy = K(1, 2);
  k.validate(context);
  return k;
}

std::vector<double> read_numbers(const fs::path& file) {
  std::vector<double> values;
  for (const NumberLine& line : read_table(file)) {
    for (const std::string& t : line.tokens) values.push_back(to_number(t, file, line.line));
  }
  return values;
}

Intrinsics pinhole(int width, int height, double f, double cx, double cy) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = f;
  k.cx = cx;
  k.cy = cy;
  return k;
}

Intrinsics read_camera_matrix_text(const fs::path& file, int width, int height) {
  const std::vector<double> values = read_numbers(file);
  if (values.size() != 9) {
    throw Error(file.string(), "expected a 3x3 camera matrix (9 numbers), found " + std::to_string(values.size()));
  }
  Eigen::Matrix3d K;
  for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = values[static_cast<std::size_t>(i)];
  return intrinsics_from_matrix(K, width, height, file.string());
}

void anchor_to_first_truth(Calibration& calibration, const GroundTruth& truth, ImportResult& result,
                           const std::string& what) {
  if (truth.frames.empty()) return;
  calibration.T_world_camera = truth.frames.front().T_world_camera;
  result.notes.push_back("T_world_camera of calibration.json is the " + what + " of frame " +
                         std::to_string(truth.frames.front().index));
}

void finish_import(RecordingWriter& writer, GroundTruth& truth, ImportResult& result, const char* source,
                   const fs::path& input, const nlohmann::json& source_frames, std::size_t frames) {
  truth.scenario = {{"source", source},
                    {"source_path", fs::absolute(input).string()},
                    {"source_frames", source_frames},
                    {"notes", result.notes}};
  if (!truth.frames.empty()) writer.write_ground_truth(truth);
  result.frames = frames;
  result.frames_with_ground_truth = truth.frames.size();
}

void apply_intrinsics_override(Calibration& calibration, const ImportOptions& options, ImportResult& result) {
  if (options.intrinsics) {
    const Intrinsics& k = *options.intrinsics;
    if (k.width != calibration.camera.width || k.height != calibration.camera.height) {
      const std::string what = "--intrinsics describe a " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                               " camera but the dataset's depth images are " +
                               std::to_string(calibration.camera.width) + "x" +
                               std::to_string(calibration.camera.height);
      if (options.intrinsics_file.empty()) throw Error(what, ErrorKind::kUsage);
      throw Error(options.intrinsics_file.string(), what, ErrorKind::kUsage);
    }
    calibration.camera = k;
    result.notes.push_back("camera model replaced by the given intrinsics");
  }
  result.camera = calibration.camera;
}

DepthImage read_next_depth(const fs::path& file, const DepthImage& first) {
  DepthImage depth = read_png16(file, "depth");
  if (!depth.same_size(first)) {
    throw Error(file.string(), "depth image is " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                                   " but the dataset's first depth image is " + std::to_string(first.width) + "x" +
                                   std::to_string(first.height));
  }
  return depth;
}

std::size_t frame_limit(std::size_t available, const ImportOptions& options) {
  return options.max_frames ? std::min(available, *options.max_frames) : available;
}

}  // namespace recal::io_detail
