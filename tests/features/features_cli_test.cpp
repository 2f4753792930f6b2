// `recal features` and `recal match` on a recording written by the test (the simulated work cell, with truth).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "recal/core/pose.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/recording.hpp"
#include "support/test_data.hpp"
#include "synthetic_scene.hpp"

namespace recal {
namespace {

// Frame 0: the reference; frame 1: the camera bumped; frame 2: an unrelated scene (other textures).
class FeaturesCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new testing::TempDir();
    const std::vector<testing::TexturedPlane> cell = testing::work_cell();
    const Eigen::Isometry3d T_world_reference = testing::overhead_camera();
    bump_ = make_pose_rpy(deg_to_rad(-1.0), deg_to_rad(1.5), deg_to_rad(0.5), Eigen::Vector3d(-0.02, 0.01, 0.02));
    const Calibration calibration = testing::work_cell_calibration(T_world_reference);
    RecordingWriter writer(recording(), calibration);
    Frame reference = testing::render(cell, calibration, T_world_reference, 1, 1.0);
    reference.index = 0;
    Frame current = testing::render(cell, calibration, T_world_reference * bump_, 2, 1.0);
    current.index = 1;
    std::vector<testing::TexturedPlane> other = cell;
    other[0].texture = testing::procedural_texture(1024, 77);
    other[1].texture = testing::procedural_texture(1024, 78);
    Frame unrelated = testing::render(other, calibration, T_world_reference, 3, 1.0);
    unrelated.index = 2;
    writer.write_frame(reference);
    writer.write_frame(current);
    writer.write_frame(unrelated);
    GroundTruth truth;
    truth.frames = {FrameTruth{0, T_world_reference, std::nullopt, std::nullopt},
                    FrameTruth{1, T_world_reference * bump_, std::nullopt, std::nullopt}};
    writer.write_ground_truth(truth);
  }
  static void TearDownTestSuite() { delete scratch_; }
  static std::string recording() { return (scratch_->path() / "cell").string(); }

  static testing::TempDir* scratch_;
  static Eigen::Isometry3d bump_;
};

testing::TempDir* FeaturesCli::scratch_ = nullptr;
Eigen::Isometry3d FeaturesCli::bump_ = Eigen::Isometry3d::Identity();

TEST_F(FeaturesCli, FeaturesReportsCountsTimingsAndDraws) {
  const std::string png = (scratch_->path() / "keypoints.png").string();
  const testing::CliResult r =
      testing::run_cli("features --recording '" + recording() + "' --frame 0 --detector surf --json --draw '" + png + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["image"], "ir");
  EXPECT_GT(out["keypoints"].get<int>(), 100);
  EXPECT_GT(out["lifted"].get<int>(), 100);
  EXPECT_LE(out["lifted"].get<int>(), out["keypoints"].get<int>());
  EXPECT_EQ(out["descriptor"]["size"], 64);
  EXPECT_GT(out["timings_ms"]["detect"].get<double>(), 0.0);
  const PngHeader header = inspect_png(png);
  EXPECT_EQ(header.width, 512);
  EXPECT_EQ(header.height, 424);
  const testing::CliResult text = testing::run_cli("features --recording '" + recording() + "' --detector fast+brief");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("lifted"), std::string::npos);
}

TEST_F(FeaturesCli, MatchEstimatesTheBumpAndComparesWithTheTruth) {
  for (const std::string source : {"matches", "flow"}) {
    const testing::CliResult r = testing::run_cli("match --reference '" + recording() + "' --current '" + recording() +
                                                  "' --detector orb --source " + source + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json out = nlohmann::json::parse(r.out);
    EXPECT_EQ(out["status"], "success");
    EXPECT_EQ(out["current_frame"], 1);  // one recording: the second frame by default
    EXPECT_GT(out["inliers"].get<int>(), 50);
    EXPECT_LE(out["inliers"].get<int>(), out["matched"].get<int>());
    ASSERT_TRUE(out.contains("truth"));
    EXPECT_LT(out["truth"]["translation_error_m"].get<double>(), 0.003);
    EXPECT_LT(out["truth"]["rotation_error_deg"].get<double>(), 0.1);
    Eigen::Matrix4d M;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) M(i, j) = out["T_reference_current"][i][j].get<double>();
    }
    EXPECT_TRUE(M.isApprox(bump_.matrix(), 0.01));
  }
  const testing::CliResult text =
      testing::run_cli("match --reference '" + recording() + "' --current '" + recording() + "' --current-frame 1");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("T_reference_current"), std::string::npos);
  EXPECT_NE(text.out.find("vs truth"), std::string::npos);
}

TEST_F(FeaturesCli, UnrelatedFramesAreRejectedWithExitCodeOne) {
  const testing::CliResult r = testing::run_cli("match --reference '" + recording() + "' --current '" + recording() +
                                                "' --current-frame 2 --json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const nlohmann::json out = nlohmann::json::parse(r.out);
  EXPECT_NE(out["status"], "success");
  EXPECT_FALSE(out.contains("T_reference_current"));
}

TEST_F(FeaturesCli, BadInputIsExitCodeTwo) {
  EXPECT_EQ(testing::run_cli("features --recording '" + recording() + "' --detector mser").exit_code, 2);
  EXPECT_EQ(testing::run_cli("features --recording /nonexistent/recording").exit_code, 2);
  EXPECT_EQ(testing::run_cli("features --recording '" + recording() + "' --frame 99").exit_code, 2);
  EXPECT_EQ(testing::run_cli("features").exit_code, 2);  // --recording is required
  EXPECT_EQ(testing::run_cli("match --reference '" + recording() + "' --current '" + recording() + "' --source icp")
                .exit_code,
            2);
  EXPECT_EQ(testing::run_cli("features --help").exit_code, 0);
  EXPECT_EQ(testing::run_cli("match --help").exit_code, 0);
}

}  // namespace
}  // namespace recal
