#pragma once
// A directory under the system's temporary directory for the datasets an experiment imports, removed with
// everything in it when the object goes; and the shared datasets' folders.

#include <filesystem>
#include <string>

#include "recal/lab/experiment.hpp"

namespace recal::experiments {

class ScratchDirectory {
 public:
  /// Throws recal::Error (kRuntime) when it cannot be created.
  ScratchDirectory();
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// options.data_dir / relative; throws recal::Error (kBadInput) naming it when it is not a directory.
std::filesystem::path dataset_folder(const ExperimentOptions& options, const std::string& relative);

}  // namespace recal::experiments
