// recal register: JSON keys, the bunny pair, initial guesses, --global, exit codes and bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "cli_expect.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::expect_bad_input;
using testing::run_cli;
const auto q = testing::quoted;

Eigen::Isometry3d matrix_of(const json& rows) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = rows.at(r).at(c).get<double>();
  }
  return Eigen::Isometry3d(M);
}

TEST(CliRegister, RegistersTheBunnyPairAndPrintsTheDocumentedKeys) {
  RECAL_SHARED_DATA_OR_SKIP(bun0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(bun4, "pcl_bunny/bun4.pcd");
  const auto r = run_cli("register --source " + q(bun0) + " --target " + q(bun4) +
                         " --method gicp --rejector trimmed:0.7 --json --trace");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"T_target_source", "status", "criterion", "iterations", "num_correspondences", "fitness",
                          "inlier_rmse_m", "mse_m2", "covariance_6x6", "degenerate_dofs", "time_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["degenerate_dofs"], 0);
  EXPECT_EQ(j["covariance_6x6"].size(), 6u);
  EXPECT_EQ(j["trace"].size(), j["iterations"].get<std::size_t>());
  // The default stopping rule includes steps below 0.1 standard deviations of the pose.
  EXPECT_EQ(j["criterion"], "relative_transformation");
  EXPECT_LT(j["trace"].back()["step_sigma"].get<double>(), 0.1);
  const Eigen::Isometry3d T = matrix_of(j["T_target_source"]);
  EXPECT_LT(translation_distance_m(T, testing::pcl_bun0_to_bun4()), 1.5e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(T, testing::pcl_bun0_to_bun4())), 1.5);
  EXPECT_GT(j["time_ms"].get<double>(), 0.0);
}

TEST(CliRegister, RunsNdtFromCoarseToFineCellsGivenAListOfResolutions) {
  RECAL_SHARED_DATA_OR_SKIP(bun0, "pcl_bunny/bun0.pcd");
  RECAL_SHARED_DATA_OR_SKIP(bun4, "pcl_bunny/bun4.pcd");
  const std::string pair = "register --source " + q(bun0) + " --target " + q(bun4) +
                           " --method ndt --max-iterations 50 --max-correspondence-distance 1 --json --trace";
  const auto r = run_cli(pair + " --ndt-resolution 0.1,0.05,0.02 --ndt-min-points 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "converged");
  std::set<int> levels;
  for (const json& t : j["trace"]) levels.insert(t["level"].get<int>());
  EXPECT_EQ(levels, (std::set<int>{0, 1, 2}));
  const Eigen::Isometry3d T = matrix_of(j["T_target_source"]);
  EXPECT_LT(translation_distance_m(T, testing::pcl_bun0_to_bun4()), 1.5e-3);
  EXPECT_LT(rad_to_deg(rotation_distance_rad(T, testing::pcl_bun0_to_bun4())), 1.0);
  // One level of 3 cm cells stops short of the 34 degree turn: computed, not trusted (exit 1), and not degenerate.
  const auto one = run_cli(pair + " --ndt-resolution 0.03");
  EXPECT_EQ(one.exit_code, 1) << one.err;
  EXPECT_EQ(json::parse(one.out)["status"], "not_converged");
}

TEST(CliRegister, ReadsAnInitialGuessAsJsonOrNumbers) {
  RECAL_SHARED_DATA_OR_SKIP(bunny, "pcl_bunny/bunny.pcd");
  testing::TempDir dir;
  const Eigen::Isometry3d truth = make_pose(Eigen::Vector3d(0, 1, 0), deg_to_rad(60), Eigen::Vector3d(0.3, 0, 0));
  write_point_cloud(dir / "moved.pcd", transformed(read_point_cloud(bunny), truth.inverse()));
  // A guess 3 degrees and 5 mm off; 60 degrees from the identity would be out of reach for point-to-plane.
  const Eigen::Isometry3d guess = truth * make_pose(Eigen::Vector3d(1, 0, 0), deg_to_rad(3), Eigen::Vector3d(0.005, 0, 0));
  json guess_json = json::array();
  std::string numbers;
  for (int r = 0; r < 4; ++r) {
    guess_json.push_back(json::array());
    for (int c = 0; c < 4; ++c) {
      guess_json[r].push_back(guess.matrix()(r, c));
      numbers += std::to_string(guess.matrix()(r, c)) + (c == 3 ? "\n" : " ");
    }
  }
  testing::write_file(dir / "guess.json", json{{"T_target_source", guess_json}}.dump());
  testing::write_file(dir / "guess.txt", numbers);
  for (const char* file : {"guess.json", "guess.txt"}) {
    const auto r = run_cli("register --source " + q(dir / "moved.pcd") + " --target " + q(bunny) + " --init " +
                           q(dir / file) + " --json");
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
    const Eigen::Isometry3d T = matrix_of(json::parse(r.out)["T_target_source"]);
    EXPECT_LT(translation_distance_m(T, truth), 1e-5) << file;
  }
}

TEST(CliRegister, GlobalRegistrationFindsAFarOffPose) {
  RECAL_SHARED_DATA_OR_SKIP(bunny, "pcl_bunny/bunny.pcd");
  testing::TempDir dir;
  const Eigen::Isometry3d truth = make_pose(Eigen::Vector3d(0, 0, 1), deg_to_rad(90), Eigen::Vector3d(1.0, -0.5, 0.2));
  write_point_cloud(dir / "far.pcd", transformed(read_point_cloud(bunny), truth.inverse()));
  const auto r = run_cli("register --source " + q(dir / "far.pcd") + " --target " + q(bunny) +
                         " --global --global-voxel 0.006 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["global"]["status"], "success");
  EXPECT_LT(translation_distance_m(matrix_of(j["T_target_source"]), truth), 1e-4);
}

// The bunny turned 80 degrees and carried 2.6 m away: with the default scale (from the clouds) and no viewpoint in
// either file, the normals are oriented consistently and the placement does not matter.
TEST(CliRegister, GlobalRegistrationNeedsNeitherAScaleNorAViewpoint) {
  RECAL_SHARED_DATA_OR_SKIP(bunny, "pcl_bunny/bunny.pcd");
  testing::TempDir dir;
  const Eigen::Isometry3d truth = make_pose(Eigen::Vector3d(0, 0, 1), deg_to_rad(80), Eigen::Vector3d(2.6, 0, 0));
  write_point_cloud(dir / "far.pcd", transformed(read_point_cloud(bunny), truth));
  const auto r = run_cli("register --source " + q(bunny) + " --target " + q(dir / "far.pcd") + " --global --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["global"]["status"], "success");
  EXPECT_NEAR(j["global"]["voxel_m"].get<double>(), 0.006, 0.001);
  EXPECT_LT(translation_distance_m(matrix_of(j["T_target_source"]), truth), 1e-4);
}

TEST(CliRegister, AnUntrustworthyResultExitsWithOne) {
  // A flat patch: the pose along the patch is not determined, so the result is degenerate.
  testing::TempDir dir;
  PointCloud plane;
  for (int i = 0; i < 40; ++i) {
    for (int k = 0; k < 40; ++k) {
      plane.push_back(Eigen::Vector3f(0.01f * static_cast<float>(i), 0.01f * static_cast<float>(k), 0.5f));
    }
  }
  write_point_cloud(dir / "plane.pcd", plane);
  write_point_cloud(dir / "lifted.pcd", transformed(plane, make_pose_rpy(0, 0, 0, Eigen::Vector3d(0, 0, 0.01))));
  const auto r = run_cli("register --source " + q(dir / "lifted.pcd") + " --target " + q(dir / "plane.pcd") + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "degenerate");
  EXPECT_EQ(j["degenerate_dofs"], 3);
}

TEST(CliRegister, BadInputIsAClearErrorWithExitTwo) {
  RECAL_SHARED_DATA_OR_SKIP(bun4, "pcl_bunny/bun4.pcd");
  testing::TempDir dir;
  expect_bad_input(run_cli("register --source " + q(dir / "missing.pcd") + " --target " + q(bun4)), "missing.pcd",
                   "does not exist");
  testing::write_file(dir / "guess.txt", "1 0 0\n");
  expect_bad_input(run_cli("register --source " + q(bun4) + " --target " + q(bun4) + " --init " + q(dir / "guess.txt")),
                   "guess.txt", "16 numbers");
  expect_bad_input(run_cli("register --source " + q(bun4) + " --target " + q(bun4) + " --rejector trimmed:x"),
                   "trimmed", "needs a number");
  expect_bad_input(run_cli("register --source " + q(bun4) + " --target " + q(bun4) + " --association projective"),
                   "projective", "target camera");
  expect_bad_input(run_cli("register --source " + q(bun4) + " --target " + q(bun4) + " --global-voxel big"),
                   "--global-voxel", "'auto' or a positive scale");
  const auto usage = run_cli("register --source " + q(bun4) + " --target " + q(bun4) + " --method lsq");
  EXPECT_EQ(usage.exit_code, 2);
}

}  // namespace
}  // namespace recal
