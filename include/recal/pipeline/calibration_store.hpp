#pragma once
// The calibration the whole work cell depends on, kept safe.
//
// commit() replaces calibration.json atomically (temporary file, fsync, rename, fsync of the directory) after first
// filing the calibration it replaces under calibration_history/ beside it, with a name that is never reused
// (UTC time to the microsecond, process id, sequence). Writers are serialised by an advisory lock
// (calibration.json.lock), which the kernel releases if a writer dies, so two processes committing at once both
// land, in some order, and the history holds every calibration that was ever current. A crash or kill at any point
// leaves calibration.json either old or new, complete.
// Thread-safety: every member is const and reentrant; commits from several threads of one process are serialised
// by the same lock, each call taking it on a descriptor of its own.

#include <filesystem>
#include <vector>

#include "recal/core/calibration.hpp"

namespace recal {

class CalibrationStore {
 public:
  /// `calibration_file` need not exist yet (the first commit creates it).
  explicit CalibrationStore(std::filesystem::path calibration_file);

  const std::filesystem::path& file() const { return file_; }
  /// calibration_history/ next to the file.
  std::filesystem::path history_directory() const;

  /// Reads and validates the current calibration (throws recal::Error naming the file).
  Calibration load() const;
  /// Validates `updated`, files the current calibration in the history, then replaces it. Returns the history entry
  /// written (empty when there was no previous calibration). Throws recal::Error (kRuntime) if a write fails; the
  /// current file is untouched then.
  std::filesystem::path commit(const Calibration& updated) const;
  /// History entries, oldest first.
  std::vector<std::filesystem::path> history() const;

 private:
  std::filesystem::path file_;
};

}  // namespace recal
