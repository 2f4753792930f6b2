#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <set>
#include <thread>

#include "recal/core/error.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

Calibration calibration_with_x(double x) {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.T_world_camera.translation() = Eigen::Vector3d(x, 0.25, 1.4);
  return c;
}

double x_of(const std::filesystem::path& file) { return read_calibration(file).T_world_camera.translation().x(); }

TEST(CalibrationStore, CommitKeepsThePreviousInTheHistory) {
  testing::TempDir dir;
  const CalibrationStore store(dir / "calibration.json");
  EXPECT_TRUE(store.commit(calibration_with_x(1)).empty());
  const auto entry = store.commit(calibration_with_x(2));
  ASSERT_FALSE(entry.empty());
  EXPECT_DOUBLE_EQ(x_of(entry), 1.0);
  EXPECT_DOUBLE_EQ(store.load().T_world_camera.translation().x(), 2.0);
  store.commit(calibration_with_x(3));
  const auto history = store.history();
  ASSERT_EQ(history.size(), 2u);
  EXPECT_DOUBLE_EQ(x_of(history[0]), 1.0);
  EXPECT_DOUBLE_EQ(x_of(history[1]), 2.0);
}

TEST(CalibrationStore, RefusesAnInvalidCalibrationAndKeepsTheOld) {
  testing::TempDir dir;
  const CalibrationStore store(dir / "calibration.json");
  store.commit(calibration_with_x(1));
  Calibration bad = calibration_with_x(2);
  bad.T_world_camera.matrix()(0, 0) = 2.0;  // not a rotation
  EXPECT_THROW(store.commit(bad), Error);
  EXPECT_DOUBLE_EQ(store.load().T_world_camera.translation().x(), 1.0);
  EXPECT_TRUE(store.history().empty());
}

TEST(CalibrationStore, UnwritableDirectoryIsARuntimeError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  testing::TempDir dir;
  std::filesystem::create_directory(dir / "locked");
  std::filesystem::permissions(dir / "locked", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const CalibrationStore store(dir / "locked" / "calibration.json");
  try {
    store.commit(calibration_with_x(1));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRuntime);
  }
}

// Two processes commit at once: both series land and the history holds every calibration that was ever current.
TEST(CalibrationStore, ConcurrentWritersLoseNothing) {
  testing::TempDir dir;
  const CalibrationStore store(dir / "calibration.json");
  store.commit(calibration_with_x(0));
  constexpr int kPerWriter = 15;
  pid_t children[2];
  for (int w = 0; w < 2; ++w) {
    children[w] = ::fork();
    ASSERT_GE(children[w], 0);
    if (children[w] == 0) {
      for (int i = 1; i <= kPerWriter; ++i) store.commit(calibration_with_x(w * 100 + i));
      ::_exit(0);
    }
  }
  for (pid_t child : children) {
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  std::set<double> seen{x_of(store.file())};
  for (const auto& entry : store.history()) seen.insert(x_of(entry));
  EXPECT_EQ(seen.size(), 2u * kPerWriter + 1);
  EXPECT_EQ(store.history().size(), 2u * kPerWriter);
}

// A writer killed at random moments never leaves calibration.json missing or corrupt.
TEST(CalibrationStore, KilledWriterNeverCorruptsTheCalibration) {
  testing::TempDir dir;
  const CalibrationStore store(dir / "calibration.json");
  store.commit(calibration_with_x(0));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> delay_us(0, 4000);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 1;; ++i) store.commit(calibration_with_x(iteration * 1000 + i));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_NO_THROW(store.load()) << "iteration " << iteration;
  }
  // The lock died with each writer: a new commit still goes through.
  EXPECT_NO_THROW(store.commit(calibration_with_x(-1)));
  for (const auto& entry : store.history()) ASSERT_NO_THROW(read_calibration(entry)) << entry;
}

}  // namespace
}  // namespace recal
