// `recal experiment monitor --quick`: the bump monitor's false-alarm and detection tables come out complete and hold
// what the main job promises on the quick grid (no false alarm, every 2 mm / 0.1 deg bump confirmed within 3 frames).
#include <gtest/gtest.h>

#include <filesystem>

#include "recal/lab/csv.hpp"
#include "recal/lab/experiment.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

TEST(MonitorSoak, QuickGridHasNoFalseAlarmAndConfirmsEveryBump) {
  testing::TempDir dir;
  ExperimentOptions options;
  options.out_dir = dir.path();
  options.quick = true;
  options.num_threads = 2;
  const ExperimentOutput out = run_experiment("monitor", options);
  EXPECT_TRUE(std::filesystem::is_regular_file(out.summary));
  EXPECT_TRUE(std::filesystem::is_regular_file(out.directory / "monitor.png"));

  const CsvTable frames = read_csv(out.directory / "monitor_frames.csv");
  EXPECT_EQ(frames.rows.size(), 20u);  // 2 streams x 10 frames
  for (const auto& row : frames.rows) {
    EXPECT_EQ(row[frames.column("event")], "0") << "false alarm in stream " << row[frames.column("stream")]
                                                << " frame " << row[frames.column("frame")];
  }
  const CsvTable bumps = read_csv(out.directory / "monitor_bumps.csv");
  ASSERT_FALSE(bumps.rows.empty());
  for (const auto& row : bumps.rows) {
    const int at = std::stoi(row[bumps.column("confirmed_at_frame")]);
    EXPECT_GE(at, 1) << row[bumps.column("bump")] << " not confirmed";
    EXPECT_LE(at, 3) << row[bumps.column("bump")];
  }
}

}  // namespace
}  // namespace recal::experiments
