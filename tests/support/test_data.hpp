#pragma once
// Where tests find the shared real datasets and the CLI, and a scratch directory per test.
//
// Real data lives outside the repository (../shared/data next to the checkout; RECAL_SHARED_DATA overrides).
// With CI=true a missing dataset fails the test; elsewhere it skips with a message.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace recal::testing {

/// Root of the shared datasets, or empty when it does not exist.
std::filesystem::path shared_data_root();
/// `relative` under the shared data root, or empty when it does not exist.
std::filesystem::path shared_data(const std::string& relative);
/// True when the environment says CI=true (missing data is then a failure, not a skip).
bool in_ci();
/// PCL's ground truth for its bunny scans bun0 -> bun4 (T_bun4_bun0; pcl_bunny/SOURCE.md, PCL's test_registration.cpp
/// `bun0_to_bun4_groundtruth`): a 34.4 degree rotation about +y, given to 6 digits and made orthonormal here.
Eigen::Isometry3d pcl_bun0_to_bun4();
/// Path of the built `recal` executable.
std::filesystem::path cli_path();

/// Result of running the CLI: exit status (or -signal), captured stdout and stderr.
struct CliResult {
  int exit_code = -1;
  bool signaled = false;
  std::string out;
  std::string err;
};
/// Runs `recal <arguments>` (arguments are passed through a shell: quote paths with spaces).
CliResult run_cli(const std::string& arguments);
/// Runs a shell command line (the CLI under a wrapper or with an environment), capturing it as run_cli does.
CliResult run_shell(const std::string& command_line);

/// A fresh empty directory, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// `recal <arguments>` running in the background with stdout and stderr captured, for tests that act while it runs
/// (a writer feeding a monitor, an import killed midway). Killed if it still runs when the object goes away.
class CliProcess {
 public:
  explicit CliProcess(const std::vector<std::string>& arguments);
  ~CliProcess();
  CliProcess(const CliProcess&) = delete;
  CliProcess& operator=(const CliProcess&) = delete;

  /// What it has written on stdout so far.
  std::string out_so_far() const;
  /// Sends `signal` unless it is 0, waits for the end and returns what it did.
  CliResult finish(int signal = 0);

 private:
  TempDir scratch_;
  int pid_ = -1;
};

/// Writes `bytes` to `path` (creating parent directories).
void write_file(const std::filesystem::path& path, const std::string& bytes);
/// Reads a whole file.
std::string read_file(const std::filesystem::path& path);

}  // namespace recal::testing

/// Declares `const std::filesystem::path var` for a shared dataset path, or skips (fails under CI) when missing.
#define RECAL_SHARED_DATA_OR_SKIP(var, relative)                                                          \
  const std::filesystem::path var = ::recal::testing::shared_data(relative);                             \
  if (var.empty()) {                                                                                      \
    if (::recal::testing::in_ci()) {                                                                      \
      FAIL() << "shared dataset missing under CI: " << (relative) << " (set RECAL_SHARED_DATA)";          \
    } else {                                                                                              \
      GTEST_SKIP() << "shared dataset not found: " << (relative) << " (set RECAL_SHARED_DATA to run it)"; \
    }                                                                                                     \
  }
