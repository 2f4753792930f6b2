// `recal experiment`: the quick runs write sane CSV, plots and summaries; bad names and missing data are usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "recal/core/error.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/experiment.hpp"
#include "experiments/output_checks.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kMethods = {"icp", "nicp", "gicp", "ndt", "global+fine"};

using testing_checks::expect_finite_columns;

void expect_png(const fs::path& file, int width) { testing_checks::expect_png(file, width, 500); }

std::vector<fs::path> listed_files(const std::string& out) {
  std::vector<fs::path> files;
  std::size_t start = 0;
  while (start < out.size()) {
    const std::size_t end = out.find('\n', start);
    files.emplace_back(out.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return files;
}

TEST(ExperimentCli, BunnySweepQuickWritesSaneResults) {
  RECAL_SHARED_DATA_OR_SKIP(data, "pcl_bunny");
  testing::TempDir dir;
  const testing::CliResult r = testing::run_cli("experiment bunny-sweep --quick --threads 2 --out '" +
                                                dir.path().string() + "' --data '" + data.parent_path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Not a terminal: one plain progress line per stage, no bar.
  EXPECT_NE(r.err.find("Test 7: rotation + 0.5 m x+y+z (about y)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);

  const fs::path out = dir / "bunny-sweep";
  const CsvTable csv = read_csv(out / "bunny_sweep.csv");
  // 3 translation tests + 4 rotation tests x 2 axes, 5 values each, 5 methods.
  ASSERT_EQ(csv.rows.size(), (3 + 4 * 2) * 5 * kMethods.size());
  expect_finite_columns(csv, {"value", "tx_m", "ty_m", "tz_m", "angle_deg", "iterations", "correspondences", "mse_m2",
                              "translation_error_m", "rotation_error_deg", "max_displacement_m", "fitness",
                              "time_ms"});
  std::map<std::string, std::set<std::string>> methods_per_group;
  std::map<std::string, int> correct_per_method;
  const std::size_t test = csv.column("test"), axis = csv.column("rotation_axis"), method = csv.column("method"),
                    correct = csv.column("correct"), value = csv.column("value"), mse = csv.column("mse_m2");
  for (const auto& row : csv.rows) {
    methods_per_group[row[test] + "/" + row[axis]].insert(row[method]);
    ASSERT_TRUE(row[correct] == "0" || row[correct] == "1");
    correct_per_method[row[method]] += row[correct] == "1";
    EXPECT_GE(std::stod(row[mse]), 0);
    // No motion: the methods that align points exactly must find the identity.
    if (row[test] == "1" && std::stod(row[value]) == 0 && row[method] != "ndt") {
      EXPECT_EQ(row[correct], "1") << row[method];
    }
  }
  EXPECT_EQ(methods_per_group.size(), 11u);
  for (const auto& [group, names] : methods_per_group) EXPECT_EQ(names, kMethods) << group;
  // recal's global+fine needs no guess: it is correct on (nearly) every case; ICP from identity is not.
  EXPECT_GE(correct_per_method["global+fine"], 52);
  EXPECT_LT(correct_per_method["icp"], 45);

  const std::vector<fs::path> files = listed_files(r.out);
  EXPECT_EQ(files.size(), 11u + 3u);
  const CsvTable per_method = read_csv(out / "bunny_sweep_summary.csv");
  EXPECT_EQ(per_method.rows.size(), 11u * kMethods.size());
  expect_finite_columns(per_method, {"cases", "correct", "median_time_ms"});
  int pngs = 0;
  for (const fs::path& f : files) {
    EXPECT_TRUE(fs::is_regular_file(f)) << f;
    if (f.extension() == ".png") {
      ++pngs;
      expect_png(f, 1000);
    }
  }
  EXPECT_EQ(pngs, 11);
  const std::string summary = testing::read_file(out / "summary.md");
  for (int t = 1; t <= 7; ++t) EXPECT_NE(summary.find("Test " + std::to_string(t) + ":"), std::string::npos) << t;
  EXPECT_NE(summary.find("](test1_translation_x.png)"), std::string::npos);
  EXPECT_NE(summary.find("global+fine"), std::string::npos);
}

TEST(ExperimentCli, RealQuickWritesSaneResults) {
  RECAL_SHARED_DATA_OR_SKIP(data, "pcl_bunny");
  testing::TempDir dir;
  const testing::CliResult r = testing::run_cli("experiment real --quick --out '" + dir.path().string() +
                                                "' --data '" + data.parent_path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path out = dir / "real";
  const CsvTable csv = read_csv(out / "real.csv");
  expect_finite_columns(csv, {"iterations", "mse_m2", "translation_error_m", "rotation_error_deg",
                              "max_displacement_m", "fitness", "time_ms"});
  std::set<std::string> names;
  for (const auto& row : csv.rows) {
    names.insert(row[csv.column("method")]);
    EXPECT_EQ(row[csv.column("pair")], "bun0 -> bun4");
    if (row[csv.column("method")] == "global+fine") {
      EXPECT_EQ(row[csv.column("correct")], "1");
      EXPECT_EQ(row[csv.column("global_status")], "success");
    }
  }
  for (const std::string& m : kMethods) EXPECT_EQ(names.count(m), 1u) << m;
  const CsvTable trace = read_csv(out / "real_trace.csv");
  EXPECT_GE(trace.rows.size(), csv.rows.size());
  expect_finite_columns(trace, {"iteration", "mse_m2", "translation_error_m", "rotation_error_deg"});
  expect_png(out / "pcl_bunny_bun0_bun4.png", 1000);

  // The RGB-D pairs through the pipeline: TUM case_1 and three 7-Scenes pairs, two pipeline variants.
  const CsvTable pipeline = read_csv(out / "real_pipeline.csv");
  EXPECT_EQ(pipeline.rows.size(), (1u + 3u) * 2u);
  expect_finite_columns(pipeline, {"true_translation_m", "true_rotation_deg", "keypoint_inliers", "iterations",
                                   "translation_error_m", "rotation_error_deg", "inlier_rmse_m", "time_ms"});
  std::set<std::string> datasets;
  for (const auto& row : pipeline.rows) {
    datasets.insert(row[pipeline.column("dataset")]);
    const std::string accepted = row[pipeline.column("accepted")];
    ASSERT_TRUE(accepted == "0" || accepted == "1");
    EXPECT_EQ(accepted == "1", row[pipeline.column("reason")] == "none");
    // A wrong pose must never be accepted.
    EXPECT_EQ(row[pipeline.column("accepted_and_wrong")], "0") << row[pipeline.column("pair")];
  }
  EXPECT_EQ(datasets, (std::set<std::string>{"TUM fr1/xyz", "7-Scenes"}));
  expect_png(out / "pipeline_7scenes.png", 1000);
  const std::string summary = testing::read_file(out / "summary.md");
  EXPECT_NE(summary.find("bun0 -> bun4"), std::string::npos);
  EXPECT_NE(summary.find("### TUM fr1/xyz"), std::string::npos);
  EXPECT_NE(summary.find("### 7-Scenes"), std::string::npos);
}

// Cases run in parallel, but their results do not depend on the thread count (only the timings do).
TEST(Experiment, ResultsDoNotDependOnThreads) {
  RECAL_SHARED_DATA_OR_SKIP(data, "pcl_bunny");
  testing::TempDir dir;
  auto run = [&](int threads) {
    ExperimentOptions options;
    options.out_dir = dir / ("t" + std::to_string(threads));
    options.data_dir = data.parent_path();
    options.quick = true;
    options.num_threads = threads;
    std::size_t updates = 0;
    options.progress = [&updates](const ProgressUpdate& u) {
      EXPECT_LE(u.done, u.total);
      ++updates;
    };
    const ExperimentOutput out = run_experiment("real", options);
    EXPECT_GT(updates, out.cases);  // one per case, plus the stage starts
    std::vector<std::vector<std::string>> rows;
    for (const char* file : {"real.csv", "real_pipeline.csv"}) {
      CsvTable csv = read_csv(out.directory / file);
      const std::size_t time = csv.column("time_ms");
      for (auto& row : csv.rows) row[time].clear();
      rows.insert(rows.end(), csv.rows.begin(), csv.rows.end());
    }
    return rows;
  };
  EXPECT_EQ(run(1), run(3));
}

TEST(ExperimentCli, UnknownNameListsTheExperiments) {
  testing::TempDir dir;
  const testing::CliResult r = testing::run_cli("experiment nonsense --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bunny-sweep"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("real"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "nonsense"));
  ExperimentOptions options;
  options.out_dir = dir.path();
  options.quick = true;
  EXPECT_THROW(run_experiment("nonsense", options), Error);
}

TEST(ExperimentCli, AnUnknownSuiteDetectorIsAUsageErrorBeforeAnyScenarioRuns) {
  testing::TempDir dir;
  const testing::CliResult r =
      testing::run_cli("experiment suite --quick --detector nonsense --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nonsense"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "suite" / "suite.csv"));
}

TEST(ExperimentCli, HelpListsTheExperimentsAndOptions) {
  const testing::CliResult r = testing::run_cli("experiment --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"bunny-sweep", "real", "--out", "--quick", "--threads", "--seed", "--data"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  }
}

TEST(ExperimentCli, MissingDataIsBadInput) {
  testing::TempDir dir;
  const testing::CliResult r = testing::run_cli("experiment real --quick --out '" + dir.path().string() +
                                                "' --data '" + (dir / "no-data").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bun0.pcd"), std::string::npos) << r.err;
  const testing::CliResult threads = testing::run_cli("experiment real --threads 0 --out '" + dir.path().string() + "'");
  EXPECT_EQ(threads.exit_code, 2);
}

}  // namespace
}  // namespace recal::experiments
