#include "scratch_directory.hpp"

#include <unistd.h>

#include <atomic>

#include "recal/core/error.hpp"

namespace recal::experiments {

namespace fs = std::filesystem;

ScratchDirectory::ScratchDirectory() {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() /
          ("recal-experiment-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  fs::remove_all(path_, ec);
  if (!fs::create_directories(path_, ec) || ec) {
    throw Error(path_.string(), "cannot create a scratch directory: " + ec.message(), ErrorKind::kRuntime);
  }
}

ScratchDirectory::~ScratchDirectory() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

fs::path dataset_folder(const ExperimentOptions& options, const std::string& relative) {
  const fs::path path = options.data_dir / relative;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    throw Error(path.string(), "dataset not found (pass the shared data directory with --data)");
  }
  return path;
}

}  // namespace recal::experiments
