#pragma once
// Crash-safe file replacement: write to a temporary file beside the target, flush and fsync it, rename it over the
// target, fsync the directory. Readers see either the old or the new content, never a mix or a truncated file.

#include <filesystem>
#include <string_view>

namespace recal {

/// The same replacement written piece by piece, for content too large to hold in memory at once (a saved
/// reference model of a megapixel camera): the temporary file is created at construction, filled by write(), and
/// renamed over the target by commit(); destroyed without commit(), it removes the temporary and leaves the target
/// as it was. Each step throws recal::Error (kRuntime) naming the target when it fails.
/// Thread-safety: one writer belongs to one thread.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path file, bool durable = true);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view bytes);
  void commit();

 private:
  std::filesystem::path file_;
  std::filesystem::path temporary_;
  bool durable_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Throws recal::Error (kind kRuntime) naming `file` when any step fails; the temporary file is removed then.
/// With `durable` false the two fsync calls are skipped: the replacement is still atomic for concurrent readers
/// (they never see a partial file) but may be lost on power failure; for bulk data such as recording frames.
/// Thread-safety: concurrent calls for different files are safe; for the same file the last rename wins.
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes, bool durable = true);

}  // namespace recal
