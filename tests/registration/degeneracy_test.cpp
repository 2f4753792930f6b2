// Degeneracy: a single plane leaves 3 motions free, a plane and one edge 1, a full work cell none; the report says
// which motions, in rotation/translation terms.
#include <gtest/gtest.h>

#include "recal/registration/degeneracy.hpp"
#include "recal/registration/registration.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

using testing::bench_camera;
using testing::pinhole_camera;
using testing::render;

// Registers a scene against itself seen from a slightly moved camera, and returns the result.
RegistrationResult register_scene(const testing::Scene& scene, RegistrationMethod method) {
  const Intrinsics K = pinhole_camera(8);
  const Eigen::Isometry3d motion = make_pose_rpy(0.0, 0.0, deg_to_rad(0.5), Eigen::Vector3d(0.005, 0.0, 0.003));
  const PointCloud target = drop_invalid(render(scene, K, bench_camera(), 0.0, 1));
  const PointCloud source = drop_invalid(render(scene, K, bench_camera() * motion, 0.0, 2));
  RegistrationSettings s;
  s.method = method;
  s.max_correspondence_distance_m = 0.05;
  s.ndt.resolution_m = 0.2;
  return register_clouds(source, target, s);
}

// The world's z axis (the plane normal) and x axis (the wall's edge), in the camera (target) frame.
Eigen::Vector3d in_camera(const Eigen::Vector3d& world) { return bench_camera().linear().transpose() * world; }

TEST(Degeneracy, ASinglePlaneLeavesThreeMotionsFree) {
  // NDT's report is the point-to-plane information of its cells' planes (NdtCellPlaneModel), not its score.
  for (RegistrationMethod method : {RegistrationMethod::kNicp, RegistrationMethod::kIcp, RegistrationMethod::kGicp,
                                    RegistrationMethod::kSymmetric, RegistrationMethod::kNdt}) {
    const RegistrationResult r = register_scene(testing::plane_scene(), method);
    EXPECT_EQ(r.status, RegistrationStatus::kDegenerate) << to_string(method);
    ASSERT_EQ(r.degeneracy.degenerate_dofs, 3) << to_string(method);
    // Two translations in the plane and the rotation about its normal.
    const Eigen::Vector3d normal = in_camera(Eigen::Vector3d::UnitZ());
    // NDT's planes are its cells' covariances, fitted to the sampled points of each cell: within 0.2 degrees.
    const double tolerance = method == RegistrationMethod::kNdt ? 3e-3 : 1e-3;
    int translations = 0, rotations = 0;
    for (const DegenerateDirection& d : r.degeneracy.directions) {
      if (d.rotation_share < 0.1) {
        ++translations;
        EXPECT_NEAR(d.translation.dot(normal), 0.0, tolerance) << d.description;
      } else if (d.rotation_share > 0.9) {
        ++rotations;
        EXPECT_NEAR(std::abs(d.rotation_axis.dot(normal)), 1.0, tolerance) << d.description;
      }
    }
    EXPECT_EQ(translations, 2) << to_string(method);
    EXPECT_EQ(rotations, 1) << to_string(method);
  }
}

TEST(Degeneracy, APlaneAndOneEdgeLeaveOnlyTheSlideAlongTheEdge) {
  const RegistrationResult r = register_scene(testing::plane_and_edge_scene(), RegistrationMethod::kNicp);
  EXPECT_EQ(r.status, RegistrationStatus::kDegenerate);
  ASSERT_EQ(r.degeneracy.degenerate_dofs, 1) << r.degeneracy.relative_eigenvalues.transpose() << "\n"
                                            << r.degeneracy.directions.front().description;
  const DegenerateDirection& d = r.degeneracy.directions.front();
  EXPECT_LT(d.rotation_share, 0.1) << d.description;
  EXPECT_NEAR(std::abs(d.translation.dot(in_camera(Eigen::Vector3d::UnitX()))), 1.0, 1e-3) << d.description;
}

TEST(Degeneracy, AFullWorkCellConstrainsEverything) {
  for (RegistrationMethod method : {RegistrationMethod::kNicp, RegistrationMethod::kIcp, RegistrationMethod::kGicp,
                                    RegistrationMethod::kSymmetric, RegistrationMethod::kNdt}) {
    const RegistrationResult r = register_scene(testing::work_cell_scene(), method);
    EXPECT_EQ(r.status, RegistrationStatus::kConverged) << to_string(method);
    EXPECT_EQ(r.degeneracy.degenerate_dofs, 0) << to_string(method);
    EXPECT_TRUE(r.degeneracy.analysed);
    EXPECT_GT(r.degeneracy.relative_eigenvalues(0), 0.05) << to_string(method);
  }
}

TEST(Degeneracy, HandBuiltInformationMatrices) {
  // Translation along x unconstrained, everything else well constrained.
  Matrix6d H = Matrix6d::Identity();
  H(3, 3) = 1e-6;
  DegeneracyReport report = analyse_degeneracy(H, 1.0);
  ASSERT_EQ(report.degenerate_dofs, 1);
  EXPECT_NEAR(std::abs(report.directions[0].translation.x()), 1.0, 1e-12);
  EXPECT_EQ(report.directions[0].description, "translation along (1.00, 0.00, 0.00)");
  // Rotation about z free: reported as a rotation.
  H = Matrix6d::Identity();
  H(2, 2) = 0;
  report = analyse_degeneracy(H, 0.5);
  ASSERT_EQ(report.degenerate_dofs, 1);
  EXPECT_GT(report.directions[0].rotation_share, 0.99);
  EXPECT_NEAR(std::abs(report.directions[0].rotation_axis.z()), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(report.condition_number));
  // Scale normalisation: the same geometry at 10x the size gives the same relative eigenvalues.
  Matrix6d small = Matrix6d::Identity(), large = Matrix6d::Identity();
  small.topLeftCorner<3, 3>() *= 0.01;  // rotation information ~ L^2 with L = 0.1 m
  large.topLeftCorner<3, 3>() *= 1.0;   // L = 1 m
  EXPECT_LT((analyse_degeneracy(small, 0.1).relative_eigenvalues - analyse_degeneracy(large, 1.0).relative_eigenvalues)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_FALSE(analyse_degeneracy(Matrix6d::Zero(), 1.0).analysed);
}

}  // namespace
}  // namespace recal
