#include "recal/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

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

void write_file_atomically(const fs::path& file, std::string_view bytes, bool durable) {
  if (file.filename().empty()) throw Error(file.string(), "not a file name", ErrorKind::kUsage);
  const fs::path directory = file.parent_path();
  const fs::path temporary = directory / temporary_name(file);
  int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail(file, "cannot create a temporary file beside it", errno);
  try {
    write_all(fd, bytes, file);
    if (durable && ::fsync(fd) != 0) fail(file, "fsync failed", errno);
    const int rc = ::close(fd);
    fd = -1;
    if (rc != 0) fail(file, "close failed", errno);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  if (::rename(temporary.c_str(), file.c_str()) != 0) {
    const int error_number = errno;
    ::unlink(temporary.c_str());
    fail(file, "rename over the target failed", error_number);
  }
  if (durable) sync_directory(directory, file);
}

}  // namespace recal
