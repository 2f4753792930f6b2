// Each rejector on a hand-built set of pairs whose right answer is known.
#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/registration/engine/rejectors.hpp"

namespace recal {
namespace {

// Pairs with the given target indices and distances [m] (kNoMatch allowed).
Correspondences pairs_of(const std::vector<std::uint32_t>& targets, const std::vector<float>& distances_m) {
  Correspondences c;
  c.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    c.target[i] = targets[i];
    c.distance_sq[i] = distances_m[i] * distances_m[i];
  }
  return c;
}

std::vector<bool> kept(const Correspondences& c) {
  std::vector<bool> k;
  for (std::size_t i = 0; i < c.size(); ++i) k.push_back(c.matched(i));
  return k;
}

const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

TEST(Rejectors, FixedDistanceDropsPairsBeyondIt) {
  Correspondences c = pairs_of({0, 1, 2, kNoMatch, 4}, {0.01f, 0.05f, 0.02f, 0.0f, 0.0301f});
  DistanceRejector(0.03).reject(kIdentity, 1, c);
  EXPECT_EQ(kept(c), (std::vector<bool>{true, false, true, false, false}));
  EXPECT_THROW(DistanceRejector(0.0), Error);
}

TEST(Rejectors, MedianDistanceScalesWithTheMedian) {
  // Distances 1..9 mm: median 5 mm; factor 1.5 -> 7.5 mm gate.
  std::vector<std::uint32_t> targets;
  std::vector<float> d;
  for (int k = 1; k <= 9; ++k) {
    targets.push_back(static_cast<std::uint32_t>(k));
    d.push_back(0.001f * static_cast<float>(k));
  }
  Correspondences c = pairs_of(targets, d);
  MedianDistanceRejector(1.5).reject(kIdentity, 1, c);
  EXPECT_EQ(c.count_matched(), 7u);
  EXPECT_FALSE(c.matched(7));  // 8 mm
  // The floor keeps everything within it even when the median is tiny.
  Correspondences d2 = pairs_of(targets, d);
  MedianDistanceRejector(0.1, 0.02).reject(kIdentity, 1, d2);
  EXPECT_EQ(d2.count_matched(), 9u);
}

TEST(Rejectors, OneToOneKeepsTheClosestPairPerTargetPoint) {
  // Targets: 5 <- sources 0 (3 mm), 2 (1 mm), 4 (1 mm, tie: lower source index 2 wins); 7 <- source 1 only.
  Correspondences c = pairs_of({5, 7, 5, kNoMatch, 5}, {0.003f, 0.010f, 0.001f, 0.0f, 0.001f});
  OneToOneRejector rejector(8);
  rejector.reject(kIdentity, 1, c);
  EXPECT_EQ(kept(c), (std::vector<bool>{false, true, true, false, false}));
  // Its scratch is clean again: a second, unrelated batch is judged on its own.
  Correspondences second = pairs_of({5, 6}, {0.5f, 0.5f});
  rejector.reject(kIdentity, 1, second);
  EXPECT_EQ(second.count_matched(), 2u);
}

TEST(Rejectors, NormalAngleComparesTheRotatedSourceNormal) {
  PointCloud source, target;
  for (int i = 0; i < 3; ++i) {
    source.push_back(Eigen::Vector3f(static_cast<float>(i), 0, 0));
    target.push_back(Eigen::Vector3f(static_cast<float>(i), 0, 0));
  }
  source.normals = {Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX()};
  target.normals = {Eigen::Vector3f::UnitX(), Eigen::Vector3f(0, 0.5f, 0.866f), Eigen::Vector3f::UnitX()};
  ProblemAttributes a;
  a.source.normals = a.target.normals = true;
  const RegistrationProblem problem(source, target, a);
  const NormalAngleRejector rejector(problem, 45.0);
  // Identity: 90 deg (rejected), 30 deg (kept), 0 deg (kept).
  Correspondences c = pairs_of({0, 1, 2}, {0, 0, 0});
  rejector.reject(kIdentity, 1, c);
  EXPECT_EQ(kept(c), (std::vector<bool>{false, true, true}));
  // Rotating the source by 90 deg about y turns z into x: the first pair now agrees, the third does not.
  Correspondences r = pairs_of({0, 1, 2}, {0, 0, 0});
  rejector.reject(make_pose(Eigen::Vector3d::UnitY(), kPi / 2, Eigen::Vector3d::Zero()), 1, r);
  EXPECT_TRUE(r.matched(0));
  EXPECT_FALSE(r.matched(2));
  // Unoriented normals: a flipped normal is the same plane.
  target.normals[2] = -Eigen::Vector3f::UnitX();
  const RegistrationProblem flipped(source, target, a);
  Correspondences u = pairs_of({0, 1, 2}, {0, 0, 0});
  NormalAngleRejector(flipped, 45.0, true).reject(kIdentity, 1, u);
  EXPECT_TRUE(u.matched(2));
}

TEST(Rejectors, TargetViewDropsWhatTheTargetCameraDidNotSee) {
  // Target in its camera's frame; source points 2 m ahead: on the optical axis, 1.5 m to the side (outside the
  // Kinect v2's 70 deg field of view), and behind the camera.
  const Intrinsics K = Intrinsics::kinect_v2();
  PointCloud source, target;
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(0, 0, 2), Eigen::Vector3f(1.5f, 0, 2), Eigen::Vector3f(0, 0, -2)}) {
    source.push_back(p);
    target.push_back(Eigen::Vector3f(0, 0, 2));
  }
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  const ViewRejector rejector(problem, K, kIdentity);
  Correspondences c = pairs_of({0, 1, 2}, {0, 0, 0});
  rejector.reject(problem.to_centred(kIdentity), 1, c);
  EXPECT_EQ(kept(c), (std::vector<bool>{true, false, false}));
  // The estimate decides: the source shifted 1.5 m back along x brings the second point into view and sends the
  // first out of it.
  Correspondences shifted = pairs_of({0, 1, 2}, {0, 0, 0});
  const Eigen::Isometry3d T(Eigen::Translation3d(-1.5, 0, 0));
  rejector.reject(problem.to_centred(T), 1, shifted);
  EXPECT_EQ(kept(shifted), (std::vector<bool>{false, true, false}));
  // The target's pose in its camera counts: the same target seen from a camera 1.5 m along +x sees the second.
  const ViewRejector moved(problem, K, Eigen::Isometry3d(Eigen::Translation3d(-1.5, 0, 0)));
  Correspondences seen = pairs_of({0, 1, 2}, {0, 0, 0});
  moved.reject(problem.to_centred(kIdentity), 1, seen);
  EXPECT_EQ(kept(seen), (std::vector<bool>{false, true, false}));
}

TEST(Rejectors, TrimmedKeepsTheBestFraction) {
  Correspondences c = pairs_of({0, 1, 2, 3, 4, 5, 6, 7, 8, kNoMatch},
                               {0.009f, 0.001f, 0.008f, 0.002f, 0.007f, 0.003f, 0.006f, 0.004f, 0.005f, 0.0f});
  TrimmedRejector(0.5).reject(kIdentity, 1, c);  // 9 pairs: keep ceil(4.5) = 5 closest (1-5 mm)
  EXPECT_EQ(kept(c), (std::vector<bool>{false, true, false, true, false, true, false, true, true, false}));
  // Ties at the limit are kept in source order until the count is reached.
  Correspondences t = pairs_of({0, 1, 2, 3}, {0.001f, 0.002f, 0.002f, 0.002f});
  TrimmedRejector(0.5).reject(kIdentity, 1, t);
  EXPECT_EQ(kept(t), (std::vector<bool>{true, true, false, false}));
  EXPECT_THROW(TrimmedRejector(0.0), Error);
  EXPECT_THROW(TrimmedRejector(1.5), Error);
}

}  // namespace
}  // namespace recal
