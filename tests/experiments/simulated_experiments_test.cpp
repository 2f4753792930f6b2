// The experiments on simulated work cells (workcell, keypoints, suite, select-detector): their quick runs write sane
// CSV, plots and summaries with every method present; the suite's scenarios are seeded and span the stated ranges;
// the detector choice lands in the calibration and the reference model uses it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/experiment.hpp"
#include "recal/lab/keypoints.hpp"
#include "recal/lab/select_detector.hpp"
#include "recal/lab/suite.hpp"
#include "recal/lab/workcell.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/sim/scenario.hpp"
#include "experiments/output_checks.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

namespace fs = std::filesystem;

void expect_finite(const CsvTable& table, const std::vector<std::string>& columns) {
  testing_checks::expect_finite_columns(table, columns);
}

void expect_png(const fs::path& file) { testing_checks::expect_png(file, 1000); }

std::set<std::string> column_values(const CsvTable& table, const std::string& column) {
  std::set<std::string> values;
  for (const auto& row : table.rows) values.insert(row[table.column(column)]);
  return values;
}

ExperimentOutput run_quick(const std::string& name, const fs::path& out, int threads = 2) {
  ExperimentOptions options;
  options.out_dir = out;
  options.quick = true;
  options.num_threads = threads;
  return run_experiment(name, options);
}

TEST(WorkcellExperiment, QuickRunHasEveryMethodAndRecal) {
  testing::TempDir dir;
  const ExperimentOutput out = run_quick("workcell", dir.path());
  const CsvTable csv = read_csv(out.directory / "workcell.csv");
  EXPECT_EQ(csv.rows.size(), workcell_cases(true).size() * (workcell_methods().size() + 1));
  EXPECT_EQ(column_values(csv, "method"), (std::set<std::string>{"icp", "gicp", "nicp", "ndt", "recal"}));
  EXPECT_EQ(column_values(csv, "case"), (std::set<std::string>{"full", "no-floor", "bench-shift"}));
  expect_finite(csv, {"mse_m2", "translation_error_m", "rotation_error_deg", "cpu_ms", "iterations"});
  for (const auto& row : csv.rows) {
    EXPECT_GT(std::stod(row[csv.column("source_points")]), 1000) << row[csv.column("case")];
    if (row[csv.column("method")] == "recal") {
      // recal's verdict is reported, and an accepted result is a right one (5 mm, 0.25 deg at most).
      const std::string verdict = row[csv.column("verdict")];
      EXPECT_TRUE(verdict.rfind("accepted", 0) == 0 || verdict.rfind("rejected", 0) == 0) << verdict;
      if (verdict.rfind("accepted", 0) == 0) {
        EXPECT_LT(std::stod(row[csv.column("translation_error_m")]), 0.005) << row[csv.column("case")];
        EXPECT_LT(std::stod(row[csv.column("rotation_error_deg")]), 0.25) << row[csv.column("case")];
      }
    }
  }
  expect_png(out.directory / "workcell.png");
  const std::string summary = testing::read_file(out.summary);
  EXPECT_NE(summary.find("full cloud (Table 3)"), std::string::npos);
  EXPECT_NE(summary.find("1.14e-02"), std::string::npos) << "the study's number beside recal's";
}

TEST(KeypointsExperiment, QuickRunHasEveryDetectorAndBothMethods) {
  testing::TempDir dir;
  const ExperimentOutput out = run_quick("keypoints", dir.path());
  const CsvTable csv = read_csv(out.directory / "keypoints.csv");
  const std::vector<std::string> detectors = keypoint_detectors(true);
  EXPECT_EQ(csv.rows.size(), keypoint_cases(true).size() * detectors.size() * 2);
  EXPECT_EQ(column_values(csv, "detector"), std::set<std::string>(detectors.begin(), detectors.end()));
  EXPECT_EQ(column_values(csv, "method"), (std::set<std::string>{"study-icp", "recal"}));
  expect_finite(csv, {"registration_ms", "detection_ms", "current_keypoints", "reference_keypoints"});
  for (const auto& row : csv.rows) {
    EXPECT_GT(std::stoi(row[csv.column("current_keypoints")]), 20) << row[csv.column("detector")];
    // Every detector registers these small motions with recal's method.
    if (row[csv.column("method")] == "recal") {
      EXPECT_EQ(row[csv.column("correct")], "1") << row[csv.column("detector")];
    }
  }
  const CsvTable dense = read_csv(out.directory / "keypoints_dense.csv");
  EXPECT_EQ(dense.rows.size(), keypoint_cases(true).size());
  expect_finite(dense, {"cpu_ms", "translation_error_m", "rotation_error_deg", "mse_m2"});
  expect_png(out.directory / "keypoints_error.png");
  expect_png(out.directory / "keypoints_time.png");
  EXPECT_NE(testing::read_file(out.summary).find("Keypoint vs dense registration time"), std::string::npos);
  // The full grid is the study's twelve cases with every detector recal offers.
  EXPECT_EQ(keypoint_cases(false).size(), 12u);
  EXPECT_EQ(keypoint_detectors(false), detector_names());
}

TEST(SuiteExperiment, ScenariosAreSeededAndSpanTheStatedRanges) {
  const std::vector<SuiteScenario> a = suite_scenarios(7, false);
  ASSERT_EQ(a.size(), 500u);
  const std::vector<SuiteScenario> b = suite_scenarios(7, false);
  std::map<std::string, int> kinds;
  double max_bump = 0, max_large = 0, max_large_deg = 0, max_shift = 0;
  int people = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].spec.camera_motion.translation_m, b[i].spec.camera_motion.translation_m);
    EXPECT_EQ(a[i].spec.seed, b[i].spec.seed);
    ++kinds[a[i].kind];
    people += a[i].spec.people_current;
    if (a[i].kind == "camera-bump") {
      max_bump = std::max(max_bump, a[i].spec.camera_motion.translation_norm_m());
      EXPECT_LE(rad_to_deg(a[i].spec.camera_motion.angle_rad()), 10.0 + 1e-9);
    } else if (a[i].kind == "large") {
      max_large = std::max(max_large, a[i].spec.camera_motion.translation_norm_m());
      max_large_deg = std::max(max_large_deg, rad_to_deg(a[i].spec.camera_motion.angle_rad()));
    } else {
      max_shift = std::max(max_shift, a[i].spec.bench_motion.translation_norm_m());
      EXPECT_TRUE(a[i].spec.camera_motion.is_identity());
    }
  }
  EXPECT_EQ(kinds["camera-bump"], 300);
  EXPECT_EQ(kinds["bench-shift"], 100);
  EXPECT_EQ(kinds["large"], 100);
  EXPECT_GT(max_bump, 0.18);
  EXPECT_LE(max_bump, 0.2);
  EXPECT_GT(max_large, 0.45);
  EXPECT_LE(max_large, 0.5);
  EXPECT_GT(max_large_deg, 40);
  EXPECT_LE(max_large_deg, 45 + 1e-9);
  EXPECT_GT(max_shift, 0.18);
  EXPECT_GT(people, 200);
  EXPECT_LT(people, 400);
  EXPECT_NE(suite_scenarios(8, false)[0].spec.seed, a[0].spec.seed);
  EXPECT_EQ(suite_scenarios(7, true).size(), 10u);
}

TEST(SuiteExperiment, QuickRunReportsVerdictsErrorsAndTimes) {
  testing::TempDir dir;
  const ExperimentOutput out = run_quick("suite", dir.path());
  const CsvTable csv = read_csv(out.directory / "suite.csv");
  ASSERT_EQ(csv.rows.size(), 10u);
  expect_finite(csv, {"translation_error_m", "rotation_error_deg", "prepare_ms", "coarse_ms", "fine_ms",
                      "verdict_ms", "total_ms", "true_translation_m"});
  int accepted = 0;
  for (const auto& row : csv.rows) {
    const bool a = row[csv.column("accepted")] == "1";
    accepted += a;
    EXPECT_EQ(a, row[csv.column("reason")] == "none");
    const bool within = std::stod(row[csv.column("translation_error_m")]) <= kSuiteMaxTranslationErrorM &&
                        std::stod(row[csv.column("rotation_error_deg")]) <= kSuiteMaxRotationErrorDeg;
    EXPECT_EQ(row[csv.column("success")] == "1", a && within);
    EXPECT_EQ(row[csv.column("accepted_wrong")] == "1", a && !within);
  }
  EXPECT_GE(accepted, 5) << "most small bumps are recalibrated";
  expect_png(out.directory / "suite_errors.png");
  expect_png(out.directory / "suite_time.png");
  const std::string summary = testing::read_file(out.summary);
  for (const char* section : {"## Outcome", "## Accepted and wrong", "## Rejections by reason", "p95"}) {
    EXPECT_NE(summary.find(section), std::string::npos) << section;
  }
}

TEST(SelectDetector, ReprojectionWithoutMotionGivesTheFrameBack) {
  const sim::ScenarioResult s = sim::make_scenario("static");
  const Frame& frame = s.reference.frames.front().frame;
  const Frame same = reproject_frame(frame, s.reference.calibration, Eigen::Isometry3d::Identity(), 0, 1);
  std::size_t valid = 0, equal = 0;
  for (std::size_t k = 0; k < frame.depth.pixels.size(); ++k) {
    if (!s.reference.calibration.is_valid_depth(frame.depth.pixels[k])) continue;
    ++valid;
    equal += same.depth.pixels[k] == frame.depth.pixels[k] && same.ir->pixels[k] == frame.ir->pixels[k];
  }
  EXPECT_GT(valid, 100000u);
  EXPECT_GT(static_cast<double>(equal), 0.995 * static_cast<double>(valid));
}

TEST(SelectDetector, RankingPrefersSuccessThenAccuracyThenTime) {
  std::vector<DetectorScore> s(5);
  s[0] = {"slow", 5, 5, 0.001, 0.1, 20, 100};
  s[1] = {"fast", 5, 5, 0.001, 0.1, 5, 100};
  s[2] = {"few", 5, 3, 0.0001, 0.1, 1, 100};
  s[3] = {"precise", 5, 5, 0.0005, 0.1, 24, 100};
  s[4] = {"too-slow", 5, 5, 0.0001, 0.1, 200, 100};
  const std::vector<DetectorScore> r = rank_detectors(s, 25.0);
  EXPECT_EQ(r[0].detector, "precise");
  EXPECT_EQ(r[1].detector, "fast");
  EXPECT_EQ(r[2].detector, "slow");
  EXPECT_EQ(r[3].detector, "too-slow");  // over the time budget: after every affordable one with as many successes
  EXPECT_EQ(r[4].detector, "few");
}

TEST(SelectDetector, QuickRunStoresTheChoiceInTheCalibration) {
  testing::TempDir dir;
  const ExperimentOutput out = run_quick("select-detector", dir.path());
  const CsvTable ranking = read_csv(out.directory / "select_detector_ranking.csv");
  ASSERT_EQ(ranking.rows.size(), 3u);
  expect_finite(ranking, {"successes", "median_time_ms"});
  const Calibration chosen = read_calibration(out.directory / "calibration.json");
  ASSERT_TRUE(chosen.keypoint_detector.has_value());
  EXPECT_EQ(*chosen.keypoint_detector, ranking.rows[0][ranking.column("detector")]);
  expect_png(out.directory / "select_detector.png");

  // The reference model follows the calibration's choice unless told otherwise.
  const sim::ScenarioResult s = sim::make_scenario("static");
  Calibration calibration = s.reference.calibration;
  calibration.keypoint_detector = "akaze";
  const std::vector<Frame> frames{s.reference.frames.front().frame};
  const ReferenceModel model(calibration, frames, ReferenceOptions{});
  ASSERT_TRUE(model.has_keypoints());
  EXPECT_EQ(model.keypoint_detectors().front().registration->options().features.detector, "akaze");
  ReferenceOptions explicit_detector;
  explicit_detector.detector_from_calibration = false;
  explicit_detector.keypoints.features = parse_feature_config("surf");
  const ReferenceModel own(calibration, frames, explicit_detector);
  EXPECT_EQ(own.keypoint_detectors().front().registration->options().features.detector, "surf");
  // ORB, the default fallback, is tried after either.
  ASSERT_EQ(own.keypoint_detectors().size(), 2u);
  EXPECT_EQ(own.keypoint_detectors().back().registration->options().features.detector, "orb");
}

}  // namespace
}  // namespace recal::experiments
