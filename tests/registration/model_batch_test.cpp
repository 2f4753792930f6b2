// Each residual model's batch linearisation (the vectorised kernels included) against the sum of its per-pair
// reference terms, with weights, unmatched pairs, empty target pixels and block tails.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "recal/registration/engine/ndt.hpp"
#include "recal/registration/engine/plane_to_plane.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/engine/point_to_point.hpp"
#include "recal/registration/robust_kernel.hpp"
#include "recal/registration/engine/symmetric_point_to_plane.hpp"

namespace recal {
namespace {

// A random organized source/target pair with normals; some target pixels empty. n is not a multiple of 8 so the
// kernels' tails run.
struct Batch {
  PointCloud source, target;
  Correspondences pairs;
  std::vector<double> weights;
};

Batch make_batch(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  Batch b;
  b.target.width = n;
  b.target.height = 2;  // organized, so the grid layout keeps empty pixels in place
  b.source.width = n;
  for (std::size_t i = 0; i < 2 * n; ++i) {
    const bool empty = i % 7 == 3;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    b.target.points.push_back(empty ? Eigen::Vector3f::Constant(nan) : Eigen::Vector3f(u(rng), u(rng), u(rng) + 2));
    b.target.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
    b.target.valid.push_back(empty ? 0 : 1);
  }
  for (std::size_t i = 0; i < n; ++i) {
    b.source.points.emplace_back(u(rng), u(rng), u(rng) + 2);
    b.source.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
  }
  return b;
}

// Pairs: random target pixels (some empty, some unmatched), random weights (some zero).
void pair_up(Batch& b, const RegistrationProblem& problem, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(problem.target().size() - 1));
  std::uniform_real_distribution<double> w(0, 2);
  const std::size_t n = problem.source().size();
  b.pairs.resize(n);
  b.weights.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t j = pick(rng);
    while (!problem.target().usable(j)) j = pick(rng);
    b.pairs.target[i] = i % 5 == 1 ? kNoMatch : j;
    b.pairs.distance_sq[i] = 0;
    b.weights[i] = i % 11 == 4 ? 0.0 : w(rng);
  }
}

ProblemAttributes grid(ProblemAttributes a) {
  a.target_grid = true;
  return a;
}

// H and b from the reference functions, for scalar (J 1x6) or vector (J 3x6) residuals.
struct Reference {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double cost = 0;
  std::size_t pairs = 0;
  template <class Jacobian, class Residual>
  void add(const Jacobian& J, const Residual& r, double w) {
    H += w * J.transpose() * J;
    b += w * J.transpose() * r;
    cost += 0.5 * w * r.squaredNorm();
    ++pairs;
  }
};

void expect_system(const LinearSystem& s, const Reference& ref, double tolerance, const std::string& what) {
  const double scale = 1 + ref.H.cwiseAbs().maxCoeff();
  EXPECT_LT((s.H - ref.H).cwiseAbs().maxCoeff(), tolerance * scale) << what;
  EXPECT_LT((s.b - ref.b).cwiseAbs().maxCoeff(), tolerance * scale) << what;
  EXPECT_NEAR(s.cost, ref.cost, tolerance * (1 + ref.cost)) << what;
  EXPECT_EQ(s.num_pairs, ref.pairs) << what;
}

const Eigen::Isometry3d kPose = make_pose_rpy(0.1, -0.2, 0.3, Eigen::Vector3d(0.05, -0.02, 0.1));

TEST(ModelBatch, PointToPlaneKernelMatchesTheReference) {
  for (std::size_t n : {1u, 7u, 8u, 61u, 3001u}) {
    Batch b = make_batch(n, 1);
    const PointToPlaneModel model;
    const RegistrationProblem problem(b.source, b.target, grid(model.attributes()));
    pair_up(b, problem, 2);
    for (bool weighted : {false, true}) {
      const std::vector<double> weights = weighted ? b.weights : std::vector<double>{};
      Reference ref;
      for (std::size_t i = 0; i < problem.source().size(); ++i) {
        if (!b.pairs.matched(i) || (weighted && !(weights[i] > 0))) continue;
        const std::uint32_t j = b.pairs.target[i];
        double r;
        Eigen::Matrix<double, 1, 6> J;
        point_to_plane_residual(kPose, problem.source().point(i), problem.target().point(j),
                                problem.target().normal(j), r, J);
        ref.add(J, Eigen::Matrix<double, 1, 1>(r), weighted ? weights[i] : 1.0);
      }
      LinearSystem s;
      model.linearise(problem, kPose, b.pairs, weights, 1, s);
      // The kernel forms r and J in float from centred coordinates.
      expect_system(s, ref, 1e-5, "n = " + std::to_string(n) + (weighted ? " weighted" : ""));
      EXPECT_EQ(s.num_residuals, static_cast<double>(ref.pairs));
    }
  }
}

// The one-pass reweighting (weights formed in the vectorised kernel, the scale from sampled residuals) against the
// general path every model has (all residual sizes, the kernel's batch weights, then the weighted linearisation).
TEST(ModelBatch, PointToPlaneReweightsInOnePassAsTheGeneralPathDoes) {
  for (std::size_t n : {61u, 20001u}) {  // 20001: several blocks, a tail, and more pairs than the scale samples
    Batch b = make_batch(n, 12);
    const PointToPlaneModel model;
    const RegistrationProblem problem(b.source, b.target, grid(model.attributes()));
    pair_up(b, problem, 13);
    for (const char* name : {"huber", "cauchy", "tukey", "geman_mcclure"}) {
      const std::unique_ptr<RobustKernel> kernel = make_robust_kernel(name);
      for (bool adaptive : {false, true}) {
        KernelScale scale;
        scale.adaptive = adaptive;
        scale.value = 0.2;  // residuals here reach ~1: the fixed scale leaves some pairs beyond it
        const std::string what = std::string(name) + (adaptive ? " adaptive" : " fixed") + " n = " + std::to_string(n);
        std::vector<double> fused_weights, general_weights;
        LinearSystem fused, general;
        const double fused_scale =
            model.linearise_reweighted(problem, kPose, b.pairs, kernel.get(), scale, 1, fused_weights, fused);
        const double general_scale = model.ResidualModel::linearise_reweighted(problem, kPose, b.pairs, kernel.get(),
                                                                               scale, 1, general_weights, general);
        EXPECT_EQ(fused_scale, general_scale) << what;  // the same sample, sized by the same arithmetic
        ASSERT_EQ(fused_weights.size(), n) << what;
        ASSERT_EQ(general_weights.size(), n) << what;
        double largest_difference = 0;
        for (std::size_t i = 0; i < n; ++i) {
          if (!b.pairs.matched(i)) continue;
          largest_difference = std::max(largest_difference, std::abs(fused_weights[i] - general_weights[i]));
        }
        EXPECT_LT(largest_difference, 1e-12) << what;  // one rounding apart at most (FMA in the wide clones)
        const double tolerance = 1e-9 * (1 + general.H.cwiseAbs().maxCoeff());
        EXPECT_LT((fused.H - general.H).cwiseAbs().maxCoeff(), tolerance) << what;
        EXPECT_LT((fused.b - general.b).cwiseAbs().maxCoeff(), tolerance) << what;
        EXPECT_NEAR(fused.cost, general.cost, 1e-9 * (1 + general.cost)) << what;
        EXPECT_EQ(fused.num_pairs, general.num_pairs) << what;
        if (std::string(name) == "tukey" && !adaptive) {
          EXPECT_LT(fused.num_pairs, b.pairs.count_matched()) << what;  // Tukey gives no weight beyond c
        }
      }
    }
    std::vector<double> weights{1.0};
    LinearSystem plain, unweighted;
    EXPECT_EQ(model.linearise_reweighted(problem, kPose, b.pairs, nullptr, KernelScale{}, 1, weights, plain), 0.0);
    EXPECT_TRUE(weights.empty());  // no kernel: every pair counts fully
    model.linearise(problem, kPose, b.pairs, {}, 1, unweighted);
    EXPECT_EQ(plain.H, unweighted.H);
  }
}

TEST(ModelBatch, PointToPointMatchesTheReference) {
  Batch b = make_batch(301, 3);
  const PointToPointModel model;
  const RegistrationProblem problem(b.source, b.target, grid(model.attributes()));
  pair_up(b, problem, 4);
  Reference ref;
  for (std::size_t i = 0; i < problem.source().size(); ++i) {
    if (!b.pairs.matched(i) || !(b.weights[i] > 0)) continue;
    Eigen::Vector3d r;
    Eigen::Matrix<double, 3, 6> J;
    point_to_point_residual(kPose, problem.source().point(i), problem.target().point(b.pairs.target[i]), r, J);
    ref.add(J, r, b.weights[i]);
  }
  LinearSystem s;
  model.linearise(problem, kPose, b.pairs, b.weights, 1, s);
  expect_system(s, ref, 1e-10, "icp");
  EXPECT_EQ(s.num_residuals, 3.0 * static_cast<double>(ref.pairs));
}

TEST(ModelBatch, PlaneToPlaneMatchesTheReference) {
  Batch b = make_batch(301, 5);
  const PlaneToPlaneModel model;
  const RegistrationProblem problem(b.source, b.target, grid(model.attributes()));
  pair_up(b, problem, 6);
  Reference ref;
  for (std::size_t i = 0; i < problem.source().size(); ++i) {
    if (!b.pairs.matched(i) || !(b.weights[i] > 0)) continue;
    const std::uint32_t j = b.pairs.target[i];
    Eigen::Matrix3d M;
    ASSERT_TRUE(plane_to_plane_information(kPose, problem.source().covariance(i), problem.target().covariance(j), M));
    Eigen::Vector3d r;
    Eigen::Matrix<double, 3, 6> J;
    plane_to_plane_residual(kPose, problem.source().point(i), problem.target().point(j), M, r, J);
    ref.add(J, r, b.weights[i]);
  }
  LinearSystem s;
  model.linearise(problem, kPose, b.pairs, b.weights, 1, s);
  expect_system(s, ref, 1e-9, "gicp");
}

TEST(ModelBatch, SymmetricMatchesTheReferenceInTheCommonTangent) {
  Batch b = make_batch(301, 7);
  const SymmetricPointToPlaneModel model;
  const RegistrationProblem problem(b.source, b.target, grid(model.attributes()));
  pair_up(b, problem, 8);
  Reference ref;
  // The batch uses xi = (2 a~, t~): the rotation columns of the paper's Jacobian are halved.
  Vector6d to_common;
  to_common << 0.5, 0.5, 0.5, 1, 1, 1;
  for (std::size_t i = 0; i < problem.source().size(); ++i) {
    if (!b.pairs.matched(i) || !(b.weights[i] > 0)) continue;
    const std::uint32_t j = b.pairs.target[i];
    const Eigen::Vector3d n = kPose.linear() * problem.source().normal(i) + problem.target().normal(j);
    double r;
    Eigen::Matrix<double, 1, 6> J;
    symmetric_residual(kPose, problem.source().point(i), problem.target().point(j), n, r, J);
    ref.add(Eigen::Matrix<double, 1, 6>(J.cwiseProduct(to_common.transpose())), Eigen::Matrix<double, 1, 1>(r),
            b.weights[i]);
  }
  LinearSystem s;
  model.linearise(problem, kPose, b.pairs, b.weights, 1, s);
  expect_system(s, ref, 1e-10, "symmetric");
}

TEST(ModelBatch, NdtMatchesThePerPointScores) {
  // A target of dense blobs so that the voxel map has Gaussians.
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0, 0.03f);
  PointCloud target, source;
  for (int c = 0; c < 6; ++c) {
    const Eigen::Vector3f centre(0.25f * static_cast<float>(c % 3), 0.25f * static_cast<float>(c / 3), 1.0f);
    for (int k = 0; k < 200; ++k) target.push_back(centre + Eigen::Vector3f(g(rng), g(rng), 0.3f * g(rng)));
    for (int k = 0; k < 50; ++k) source.push_back(centre + Eigen::Vector3f(g(rng), g(rng), 0.3f * g(rng)));
  }
  NdtOptions options;
  options.resolution_m = 0.25;
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  const NdtVoxelMap map(problem.target(), options);
  ASSERT_GT(map.size(), 0u);
  const NdtModel model(map, options);
  const NdtAssociator associator(problem, map);
  const Eigen::Isometry3d T = make_pose_rpy(0.02, -0.01, 0.03, Eigen::Vector3d(0.01, 0.0, -0.01));
  Correspondences pairs;
  associator.associate(T, 1, pairs);
  const NdtScoreConstants k = ndt_score_constants(options.outlier_ratio, options.resolution_m);
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double cost = 0;
  std::size_t scored_twice = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!pairs.matched(i)) continue;
    // Every Gaussian near the point contributes, not only the associated one.
    NdtVoxelMap::NearCells cells;
    const std::size_t count = map.near(T * problem.source().point(i), true, cells);
    if (count > 1) ++scored_twice;
    for (std::size_t n = 0; n < count; ++n) {
      double f;
      Vector6d gi;
      Matrix6d Hi;
      ndt_point_score(T, problem.source().point(i), map.mean(cells[n]), map.information(cells[n]), k, f, gi, Hi);
      H += Hi;
      b += gi;
      cost += f;
    }
  }
  EXPECT_GT(scored_twice, 0u);
  LinearSystem s;
  model.linearise(problem, T, pairs, {}, 1, s);
  EXPECT_LT((s.H - H).cwiseAbs().maxCoeff(), 1e-9 * (1 + H.cwiseAbs().maxCoeff()));
  EXPECT_LT((s.b - b).cwiseAbs().maxCoeff(), 1e-9 * (1 + b.cwiseAbs().maxCoeff()));
  EXPECT_NEAR(s.cost, cost, 1e-9 * std::abs(cost));
  double value;
  Vector6d gradient;
  model.score(problem, T, pairs, {}, 1, value, gradient);
  EXPECT_NEAR(value, cost, 1e-9 * std::abs(cost));
  EXPECT_LT((gradient - b).cwiseAbs().maxCoeff(), 1e-9 * (1 + b.cwiseAbs().maxCoeff()));
  EXPECT_LT(cost, 0);  // d1 < 0: a better fit is a lower score
}

TEST(ModelBatch, ResidualSizesAreWhatTheKernelsSee) {
  Batch b = make_batch(50, 10);
  const PointToPlaneModel plane;
  const RegistrationProblem problem(b.source, b.target, grid(plane.attributes()));
  pair_up(b, problem, 11);
  std::vector<double> sizes;
  plane.residual_sizes(problem, kPose, b.pairs, 1, sizes);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (!b.pairs.matched(i)) {
      EXPECT_EQ(sizes[i], 0.0);
      continue;
    }
    const std::uint32_t j = b.pairs.target[i];
    const double r = (kPose * problem.source().point(i) - problem.target().point(j)).dot(problem.target().normal(j));
    EXPECT_NEAR(sizes[i], std::abs(r), 1e-6);  // formed in float, like the kernel
  }
}

}  // namespace
}  // namespace recal
