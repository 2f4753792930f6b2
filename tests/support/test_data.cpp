#include "test_data.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "recal/core/pose.hpp"

namespace recal::testing {

namespace fs = std::filesystem;

fs::path shared_data_root() {
  if (const char* env = std::getenv("RECAL_SHARED_DATA"); env && *env) {
    return fs::is_directory(env) ? fs::path(env) : fs::path();
  }
  const fs::path fallback = RECAL_SHARED_DATA_DEFAULT;
  return fs::is_directory(fallback) ? fs::canonical(fallback) : fs::path();
}

Eigen::Isometry3d pcl_bun0_to_bun4() {
  Eigen::Matrix4d M;
  M << 0.825336, 0, -0.564642, 0.037267, 0, 1, 0, 0, 0.564642, 0, 0.825336, 0.038325, 0, 0, 0, 1;
  Eigen::Isometry3d T(M);
  T.linear() = nearest_rotation(T.linear());
  return T;
}

fs::path shared_data(const std::string& relative) {
  const fs::path root = shared_data_root();
  if (root.empty()) return {};
  const fs::path p = root / relative;
  return fs::exists(p) ? p : fs::path();
}

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

fs::path cli_path() { return RECAL_CLI_PATH; }

namespace {

std::string slurp_and_remove(const fs::path& p) {
  std::string s = read_file(p);
  fs::remove(p);
  return s;
}

}  // namespace

CliResult run_cli(const std::string& arguments) { return run_shell("'" + cli_path().string() + "' " + arguments); }

CliResult run_shell(const std::string& command_line) {
  TempDir scratch;
  const fs::path out = scratch / "stdout", err = scratch / "stderr";
  const std::string command = command_line + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult result;
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
    // The shell reports a child killed by a signal as 128 + signal.
    result.signaled = result.exit_code > 128;
  } else if (WIFSIGNALED(status)) {
    result.exit_code = -WTERMSIG(status);
    result.signaled = true;
  }
  result.out = slurp_and_remove(out);
  result.err = slurp_and_remove(err);
  return result;
}

TempDir::TempDir() {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  const fs::path base = fs::temp_directory_path();
  for (;;) {
    path_ = base / ("recal-test-" + std::to_string(rd()) + "-" + std::to_string(counter++));
    if (fs::create_directory(path_)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

CliProcess::CliProcess(const std::vector<std::string>& arguments) {
  const std::string cli = cli_path().string();
  std::vector<char*> argv{const_cast<char*>(cli.c_str())};
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string out = (scratch_ / "stdout").string(), err = (scratch_ / "stderr").string();
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int failed = posix_spawn(&pid, cli.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (failed) ADD_FAILURE() << "cannot start " << cli;
  pid_ = failed ? -1 : pid;
}

CliProcess::~CliProcess() {
  if (pid_ > 0) finish(SIGKILL);
}

std::string CliProcess::out_so_far() const { return read_file(scratch_ / "stdout"); }

CliResult CliProcess::finish(int signal) {
  CliResult result;
  if (pid_ <= 0) return result;
  if (signal != 0) ::kill(pid_, signal);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) {
    result.exit_code = -WTERMSIG(status);
    result.signaled = true;
  }
  result.out = read_file(scratch_ / "stdout");
  result.err = read_file(scratch_ / "stderr");
  return result;
}

void write_file(const fs::path& path, const std::string& bytes) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_file(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace recal::testing
