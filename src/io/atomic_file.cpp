#include "recal/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include "recal/core/error.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& file, const std::string& step, int error_number) {
  throw Error(file.string(), step + ": " + std::strerror(error_number), ErrorKind::kRuntime);
}

// Unique per process and call, so that two threads replacing files in one directory never share a temporary.
std::string temporary_name(const fs::path& file) {
  static std::atomic<unsigned long> counter{0};
  return "." + file.filename().string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

void write_all(int fd, std::string_view bytes, const fs::path& file) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(file, "write failed", errno);
    }
    written += static_cast<std::size_t>(n);
  }
}

// A rename is durable only once the directory entry is on disk.
void sync_directory(const fs::path& directory, const fs::path& file) {
  const int fd = ::open(directory.empty() ? "." : directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail(file, "cannot open its directory to sync it", errno);
  const int rc = ::fsync(fd);
  const int error_number = errno;
  ::close(fd);
  if (rc != 0 && error_number != EINVAL) fail(file, "fsync of its directory failed", error_number);
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(fs::path file, bool durable) : file_(std::move(file)), durable_(durable) {
  if (file_.filename().empty()) throw Error(file_.string(), "not a file name", ErrorKind::kUsage);
  temporary_ = file_.parent_path() / temporary_name(file_);
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(file_, "cannot create a temporary file beside it", errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(temporary_.c_str());
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw Error(file_.string(), "written after it was committed", ErrorKind::kUsage);
  write_all(fd_, bytes, file_);
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw Error(file_.string(), "committed twice", ErrorKind::kUsage);
  if (durable_ && ::fsync(fd_) != 0) fail(file_, "fsync failed", errno);
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) fail(file_, "close failed", errno);
  if (::rename(temporary_.c_str(), file_.c_str()) != 0) fail(file_, "rename over the target failed", errno);
  committed_ = true;
  if (durable_) sync_directory(file_.parent_path(), file_);
}

void write_file_atomically(const fs::path& file, std::string_view bytes, bool durable) {
  AtomicFileWriter writer(file, durable);
  writer.write(bytes);
  writer.commit();
}

}  // namespace recal
