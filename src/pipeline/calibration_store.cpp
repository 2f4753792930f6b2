#include "recal/pipeline/calibration_store.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include "recal/core/error.hpp"
#include "recal/io/calibration_io.hpp"

namespace recal {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw Error(file.string(), what + ": " + std::strerror(errno), ErrorKind::kRuntime);
}

// Exclusive advisory lock for the lifetime of the object; released by the kernel if the process dies.
class ExclusiveLock {
 public:
  explicit ExclusiveLock(const fs::path& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) fail(path, "cannot open lock file");
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd_);
        fail(path, "cannot lock");
      }
    }
  }
  ~ExclusiveLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  ExclusiveLock(const ExclusiveLock&) = delete;
  ExclusiveLock& operator=(const ExclusiveLock&) = delete;

 private:
  int fd_ = -1;
};

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string(), "cannot read", ErrorKind::kRuntime);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

void fsync_directory(const fs::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail(directory, "cannot open directory");
  ::fsync(fd);
  ::close(fd);
}

// "20261214T170512.123456Z": sorts in time order as text.
std::string utc_stamp() {
  const auto now = std::chrono::system_clock::now();
  const long long micros = std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(micros / 1000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char date[32];
  std::strftime(date, sizeof date, "%Y%m%dT%H%M%S", &tm);
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "%s.%06lldZ", date, micros % 1000000);
  return stamp;
}

// Writes `bytes` under a new, never reused name in `directory`: temporary file, fsync, link() to the final name
// (link fails instead of overwriting), unlink of the temporary. Only called under the store's lock.
fs::path file_new_entry(const fs::path& directory, const std::string& bytes) {
  const fs::path temporary = directory / (".incoming-" + std::to_string(::getpid()));
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(temporary, "cannot create history entry");
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      ::unlink(temporary.c_str());
      fail(temporary, "cannot write history entry");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    ::unlink(temporary.c_str());
    fail(temporary, "cannot flush history entry");
  }
  ::close(fd);

  const std::string stem = utc_stamp() + "-" + std::to_string(::getpid());
  for (int sequence = 0;; ++sequence) {
    const fs::path entry = directory / (stem + "-" + std::to_string(sequence) + ".json");
    if (::link(temporary.c_str(), entry.c_str()) == 0) {
      ::unlink(temporary.c_str());
      fsync_directory(directory);
      return entry;
    }
    if (errno != EEXIST) {
      ::unlink(temporary.c_str());
      fail(entry, "cannot file history entry");
    }
  }
}

}  // namespace

CalibrationStore::CalibrationStore(fs::path calibration_file) : file_(std::move(calibration_file)) {}

fs::path CalibrationStore::history_directory() const {
  return (file_.has_parent_path() ? file_.parent_path() : fs::path(".")) / "calibration_history";
}

Calibration CalibrationStore::load() const { return read_calibration(file_); }

fs::path CalibrationStore::commit(const Calibration& updated) const {
  updated.validate(file_.string() + " (new calibration)");
  std::error_code ec;
  fs::create_directories(history_directory(), ec);
  if (ec) throw Error(history_directory().string(), "cannot create: " + ec.message(), ErrorKind::kRuntime);

  const ExclusiveLock lock(fs::path(file_.string() + ".lock"));
  fs::path entry;
  if (fs::exists(file_)) entry = file_new_entry(history_directory(), read_bytes(file_));
  write_calibration(file_, updated);  // atomic: temporary, fsync, rename, fsync of the directory
  return entry;
}

std::vector<fs::path> CalibrationStore::history() const {
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(history_directory(), ec)) {
    const std::string name = item.path().filename().string();
    if (item.is_regular_file() && item.path().extension() == ".json" && name[0] != '.') {
      entries.push_back(item.path());
    }
  }
  std::sort(entries.begin(), entries.end());
  return entries;
}

}  // namespace recal
