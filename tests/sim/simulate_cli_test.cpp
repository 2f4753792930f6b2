// `recal simulate` end to end: exit codes, files, messages.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "recal/io/recording.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using recal::testing::run_cli;

TEST(SimulateCli, WritesReferenceAndCurrentWithGroundTruth) {
  const recal::testing::TempDir dir;
  const auto r = run_cli("simulate --scenario keypoints-x --variant 10 --seed 3 --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["name"], "keypoints-x");
  EXPECT_NEAR(summary["true_translation_m"].get<double>(), 0.1, 1e-9);
  const RecordingReader current(dir / "current");
  EXPECT_EQ(current.frame_count(), 1u);
  ASSERT_TRUE(current.ground_truth().has_value());
  EXPECT_NEAR(current.ground_truth()->frames[0].T_world_camera.translation().x() -
                  RecordingReader(dir / "reference").ground_truth()->frames[0].T_world_camera.translation().x(),
              0.1, 1e-9);
}

TEST(SimulateCli, BadSceneJsonNamesTheFieldAndExitsTwo) {
  const recal::testing::TempDir dir;
  recal::testing::write_file(dir / "cell.json",
                             R"({"objects": [{"type": "box", "position": [0, 0, 0], "size": [0.1, "wide", 0.1]}]})");
  const auto r = run_cli("simulate --scene '" + (dir / "cell.json").string() + "' --scenario static --out '" +
                         (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("objects[0].size must be an array of 3 numbers"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(SimulateCli, UsageErrorsAndHelp) {
  EXPECT_EQ(run_cli("simulate --help").exit_code, 0);
  EXPECT_EQ(run_cli("simulate --list").exit_code, 0);
  const auto unknown = run_cli("simulate --scenario teleport --out /tmp/never");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("'teleport' is not a scenario"), std::string::npos) << unknown.err;
  EXPECT_EQ(run_cli("simulate --scenario static").exit_code, 2);  // no --out
  const auto scene = run_cli("simulate --print-scene filled-bench");
  ASSERT_EQ(scene.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(scene.out)["format"], "recal-scene/1");
}

}  // namespace
}  // namespace recal
