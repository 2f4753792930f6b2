// `generalization` quick: on data the built-in scenes did not make, the verdict accepts what is right, refuses what the
// geometry cannot pin, and accepts nothing wrong. A change that brings back the gates tuned on the simulator (real
// frames without IR refused as coarse_failed, benches refused as degenerate) fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "recal/io/point_cloud_io.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/experiment.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

TEST(GeneralizationExperiment, QuickRunAcceptsWhatIsRightRefusesWhatCannotBePinnedAndNothingWrong) {
  RECAL_SHARED_DATA_OR_SKIP(data, "7scenes_tsdf_fusion_sample");
  testing::TempDir dir;
  ExperimentOptions options;
  options.out_dir = dir.path();
  options.data_dir = data.parent_path();
  options.quick = true;
  options.num_threads = 2;
  options.export_cases = dir.path() / "cases";
  const ExperimentOutput out = run_experiment("generalization", options);
  const CsvTable csv = read_csv(out.directory / "generalization.csv");
  std::set<std::string> families;
  for (const auto& row : csv.rows) {
    const std::string family = row[csv.column("family")];
    const std::string what = family + ", " + row[csv.column("case")] + ", " + row[csv.column("keypoints")] +
                             ", tolerance " + row[csv.column("tolerance_m")] + " m: " + row[csv.column("reason")] +
                             ": " + row[csv.column("explanation")];
    families.insert(family);
    EXPECT_EQ(row[csv.column("accepted_wrong")], "0") << what;
    if (family == "degenerate cells") {
      EXPECT_EQ(row[csv.column("reason")], "degenerate") << what;
    }
    // Real frames re-seen from a bumped camera, with IR and with depth alone, and unmoved cells, at the default
    // tolerance and at a cell's 5 mm / 0.25 deg: accepted, right, and within the verdict's own 95 % bound.
    if (family.rfind("re-seen ", 0) == 0 || family == "unmoved cells") {
      EXPECT_EQ(row[csv.column("success")], "1") << what;
      EXPECT_EQ(row[csv.column("translation_within_bound")], "1") << what;
    }
  }
  // The cases as the peers read them (bench/peers/generalization_open3d.py): both clouds, and the truth of the run
  // of the same case in the CSV.
  std::size_t exported = 0;
  for (const auto& entry : std::filesystem::directory_iterator(options.export_cases)) {
    ++exported;
    const nlohmann::json json = nlohmann::json::parse(std::ifstream(entry.path() / "case.json"));
    const PointCloud reference = read_point_cloud(entry.path() / "reference.ply");
    const PointCloud current = read_point_cloud(entry.path() / "current.ply");
    EXPECT_GT(reference.size(), 1000u) << entry.path();
    EXPECT_GT(current.size(), 1000u) << entry.path();
    const std::vector<double> m = json.at("T_reference_current").get<std::vector<double>>();
    ASSERT_EQ(m.size(), 16u);
    const double moved = std::hypot(m[3], m[7], m[11]);
    bool found = false;
    for (const auto& row : csv.rows) {
      if (row[csv.column("case")] != json.at("case").get<std::string>() ||
          row[csv.column("family")] != json.at("family").get<std::string>()) {
        continue;
      }
      found = true;
      EXPECT_NEAR(std::stod(row[csv.column("true_translation_m")]), moved, 1e-6) << entry.path();
    }
    EXPECT_TRUE(found) << json.at("case");
  }
  EXPECT_GE(exported, families.size());
  for (const char* family : {"re-seen 7-Scenes", "re-seen TUM fr1/xyz", "re-seen Redwood living room",
                             "re-seen Azure Kinect", "procedural cells", "unmoved cells", "degenerate cells",
                             "rearranged benches", "dataset pairs"}) {
    EXPECT_TRUE(families.count(family)) << family;
  }
}

}  // namespace
}  // namespace recal::experiments
