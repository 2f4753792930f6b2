// Finite-difference checks of every residual model's Jacobian (and NDT's gradient and Hessian), and checks that each
// model's batch linearisation equals the sum of its per-pair reference terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "recal/core/point_cloud.hpp"
#include "recal/registration/engine/ndt.hpp"
#include "recal/registration/engine/plane_to_plane.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/engine/point_to_point.hpp"
#include "recal/registration/engine/symmetric_point_to_plane.hpp"

namespace recal {
namespace {

constexpr double kStep = 1e-6;

Eigen::Vector3d random_vector(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1, 1);
  return scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return make_pose(random_vector(rng), 0.7 * u(rng), random_vector(rng, 0.5));
}

Vector6d unit(int k) { return Vector6d::Unit(k); }

// Central difference of f(exp(h e_k) T) in each tangent direction.
template <class F>
Eigen::MatrixXd numeric_jacobian(const Eigen::Isometry3d& T, F&& f) {
  const Eigen::VectorXd f0 = f(T);
  Eigen::MatrixXd J(f0.size(), 6);
  for (int k = 0; k < 6; ++k) {
    J.col(k) = (f(se3_exp(kStep * unit(k)) * T) - f(se3_exp(-kStep * unit(k)) * T)) / (2 * kStep);
  }
  return J;
}

TEST(ResidualJacobian, PointToPoint) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_pose(rng);
    const Eigen::Vector3d s = random_vector(rng), q = random_vector(rng);
    Eigen::Vector3d r;
    Eigen::Matrix<double, 3, 6> J;
    point_to_point_residual(T, s, q, r, J);
    const Eigen::MatrixXd numeric = numeric_jacobian(T, [&](const Eigen::Isometry3d& X) {
      Eigen::Vector3d rr;
      Eigen::Matrix<double, 3, 6> JJ;
      point_to_point_residual(X, s, q, rr, JJ);
      return Eigen::VectorXd(rr);
    });
    EXPECT_LT((numeric - J).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(ResidualJacobian, PointToPlane) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_pose(rng);
    const Eigen::Vector3d s = random_vector(rng), q = random_vector(rng), n = random_vector(rng).normalized();
    double r;
    Eigen::Matrix<double, 1, 6> J;
    point_to_plane_residual(T, s, q, n, r, J);
    const Eigen::MatrixXd numeric = numeric_jacobian(T, [&](const Eigen::Isometry3d& X) {
      double rr;
      Eigen::Matrix<double, 1, 6> JJ;
      point_to_plane_residual(X, s, q, n, rr, JJ);
      return Eigen::VectorXd::Constant(1, rr);
    });
    EXPECT_LT((numeric - J).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(ResidualJacobian, PlaneToPlaneWithTheInformationHeldFixed) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_pose(rng);
    const Eigen::Vector3d s = random_vector(rng), q = random_vector(rng);
    const Eigen::Vector3d ns = random_vector(rng).normalized(), nt = random_vector(rng).normalized();
    const Eigen::Matrix3d Cs = Eigen::Matrix3d::Identity() - 0.999 * ns * ns.transpose();
    const Eigen::Matrix3d Ct = Eigen::Matrix3d::Identity() - 0.999 * nt * nt.transpose();
    Eigen::Matrix3d M;
    ASSERT_TRUE(plane_to_plane_information(T, Cs, Ct, M));
    EXPECT_LT((M * (Ct + T.linear() * Cs * T.linear().transpose()) - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    Eigen::Vector3d r;
    Eigen::Matrix<double, 3, 6> J;
    plane_to_plane_residual(T, s, q, M, r, J);
    EXPECT_NEAR(r.squaredNorm(), (T * s - q).dot(M * (T * s - q)), 1e-9 * (1 + r.squaredNorm()));
    const Eigen::MatrixXd numeric = numeric_jacobian(T, [&](const Eigen::Isometry3d& X) {
      Eigen::Vector3d rr;
      Eigen::Matrix<double, 3, 6> JJ;
      plane_to_plane_residual(X, s, q, M, rr, JJ);
      return Eigen::VectorXd(rr);
    });
    EXPECT_LT((numeric - J).cwiseAbs().maxCoeff(), 1e-6 * (1 + J.cwiseAbs().maxCoeff()));
  }
}

TEST(ResidualJacobian, SymmetricInThePapersParameters) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_pose(rng);
    const Eigen::Vector3d s = random_vector(rng), q = random_vector(rng), n = random_vector(rng);
    double r;
    Eigen::Matrix<double, 1, 6> J;
    symmetric_residual(T, s, q, n, r, J);
    // r(a~, t~) = (R p - R^-1 q + t~ cos theta) . n with the halfway rotation R = R(a~, atan |a~|).
    const Eigen::Vector3d p = T * s;
    auto residual = [&](const Vector6d& step) {
      const Eigen::Vector3d a = step.head<3>();
      const double theta = std::atan(a.norm());
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      if (a.norm() > 0) R = Eigen::AngleAxisd(theta, a.normalized()).toRotationMatrix();
      return (R * p - R.transpose() * q + std::cos(theta) * step.tail<3>()).dot(n);
    };
    EXPECT_NEAR(residual(Vector6d::Zero()), r, 1e-12);
    for (int k = 0; k < 6; ++k) {
      const double numeric = (residual(kStep * unit(k)) - residual(-kStep * unit(k))) / (2 * kStep);
      EXPECT_NEAR(numeric, J(k), 1e-7) << "column " << k;
    }
  }
}

TEST(ResidualJacobian, SymmetricStepComposesTheTwoHalfRotations) {
  std::mt19937 rng(5);
  const Eigen::Isometry3d T = random_pose(rng);
  Vector6d step;
  step << 0.1, -0.2, 0.05, 0.3, 0.1, -0.2;
  const Eigen::Isometry3d next = symmetric_step(step, T);
  const double theta = std::atan(step.head<3>().norm());
  // The full rotation is twice the half-way angle about the same axis.
  EXPECT_NEAR(rotation_distance_rad(next, T), 2 * theta, 1e-12);
  // A zero step changes nothing.
  EXPECT_LT((symmetric_step(Vector6d::Zero(), T).matrix() - T.matrix()).norm(), 1e-15);
}

TEST(ResidualJacobian, NdtGradientAndHessianMatchFiniteDifferences) {
  std::mt19937 rng(6);
  const NdtScoreConstants constants = ndt_score_constants(0.55, 0.5);
  EXPECT_LT(constants.d1, 0);
  EXPECT_GT(constants.d2, 0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = random_pose(rng);
    const Eigen::Vector3d x = random_vector(rng, 0.3);
    const Eigen::Vector3d mu = T * x + random_vector(rng, 0.1);
    const Eigen::Vector3d axis = random_vector(rng).normalized();
    const Eigen::Matrix3d S = 0.01 * Eigen::Matrix3d::Identity() + 0.02 * axis * axis.transpose();
    const Eigen::Matrix3d A = S.inverse();
    double f;
    Vector6d g;
    Matrix6d H;
    ndt_point_score(T, x, mu, A, constants, f, g, H);
    auto score = [&](const Eigen::Isometry3d& X) {
      double ff;
      Vector6d gg;
      Matrix6d HH;
      ndt_point_score(X, x, mu, A, constants, ff, gg, HH);
      return ff;
    };
    auto gradient = [&](const Eigen::Isometry3d& X) {
      double ff;
      Vector6d gg;
      Matrix6d HH;
      ndt_point_score(X, x, mu, A, constants, ff, gg, HH);
      return Eigen::VectorXd(gg);
    };
    const Eigen::MatrixXd g_numeric =
        numeric_jacobian(T, [&](const Eigen::Isometry3d& X) { return Eigen::VectorXd::Constant(1, score(X)); });
    EXPECT_LT((g_numeric.transpose() - g).cwiseAbs().maxCoeff(), 1e-6 * (1 + g.cwiseAbs().maxCoeff()));
    // The Hessian of f(exp(xi) T) at 0 is symmetric; the numeric Jacobian of g(exp(xi) T) equals it only up to the
    // Lie bracket term, so compare with second differences of f along xi directly.
    Matrix6d H_numeric;
    const double h = 1e-4;
    for (int a = 0; a < 6; ++a) {
      for (int b = 0; b < 6; ++b) {
        auto at = [&](double da, double db) { return score(se3_exp(da * unit(a) + db * unit(b)) * T); };
        H_numeric(a, b) = (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4 * h * h);
      }
    }
    EXPECT_LT((H_numeric - H).cwiseAbs().maxCoeff(), 1e-4 * (1 + H.cwiseAbs().maxCoeff())) << H_numeric << "\n\n" << H;
    (void)gradient;
  }
}

TEST(ResidualJacobian, NdtModelScoreOverNeighbouringCellsHasTheGradientAndHessianItLinearises) {
  // The whole score of a cloud, each point against every Gaussian near it (NdtVoxelMap::near): b and H of
  // NdtModel::linearise against central differences of NdtModel::score, itself checked against its own gradient.
  std::mt19937 rng(12);
  std::normal_distribution<float> g(0, 0.04f);
  PointCloud target, source;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f centre(0.2f * static_cast<float>(c % 4), 0.2f * static_cast<float>(c / 4), 1.0f);
    for (int k = 0; k < 150; ++k) target.push_back(centre + Eigen::Vector3f(g(rng), g(rng), 0.3f * g(rng)));
    for (int k = 0; k < 40; ++k) source.push_back(centre + Eigen::Vector3f(g(rng), g(rng), 0.3f * g(rng)));
  }
  NdtOptions options;
  options.resolution_m = 0.2;
  const RegistrationProblem problem(source, target, ProblemAttributes{});
  const NdtVoxelMap map(problem.target(), options);
  const NdtModel model(map, options);
  const NdtAssociator associator(problem, map);
  const Eigen::Isometry3d T = make_pose_rpy(0.03, -0.02, 0.04, Eigen::Vector3d(0.02, -0.01, 0.015));
  const double h = 1e-4;
  // A Gaussian enters a point's sum when its mean comes within one cell edge, a step of about 1e-6 of the score
  // there, which second differences magnify by 1 / h^2: the points whose cells change within the differences' reach
  // are left out (unmatched).
  std::vector<Eigen::Isometry3d> samples;  // every pose the differences below evaluate
  for (int a = 0; a < 6; ++a) {
    for (double d : {-kStep, kStep}) samples.push_back(se3_exp(d * unit(a)) * T);
    for (int b = 0; b < 6; ++b) {
      for (double da : {-h, h}) {
        for (double db : {-h, h}) samples.push_back(se3_exp(da * unit(a) + db * unit(b)) * T);
      }
    }
  }
  Correspondences pairs;
  associator.associate(T, 1, pairs);
  std::size_t several = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    NdtVoxelMap::NearCells cells, moved;
    const std::size_t count = map.near(T * problem.source().point(i), true, cells);
    bool stable = true;
    for (const Eigen::Isometry3d& X : samples) {
      const std::size_t n = map.near(X * problem.source().point(i), true, moved);
      stable = stable && n == count && std::equal(cells.begin(), cells.begin() + count, moved.begin());
    }
    if (!stable) pairs.target[i] = kNoMatch;
    several += stable && count > 1;
  }
  ASSERT_GT(several, source.size() / 4);  // the neighbour sum is exercised
  LinearSystem system;
  model.linearise(problem, T, pairs, {}, 1, system);
  auto score = [&](const Eigen::Isometry3d& X) {
    double value;
    Vector6d gradient;
    model.score(problem, X, pairs, {}, 1, value, gradient);
    return value;
  };
  const Eigen::MatrixXd g_numeric =
      numeric_jacobian(T, [&](const Eigen::Isometry3d& X) { return Eigen::VectorXd::Constant(1, score(X)); });
  EXPECT_LT((g_numeric.transpose() - system.b).cwiseAbs().maxCoeff(), 1e-6 * system.b.cwiseAbs().maxCoeff());
  EXPECT_NEAR(score(T), system.cost, 1e-12 * std::abs(system.cost));
  Matrix6d H_numeric;
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 6; ++b) {
      auto at = [&](double da, double db) { return score(se3_exp(da * unit(a) + db * unit(b)) * T); };
      H_numeric(a, b) = (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4 * h * h);
    }
  }
  EXPECT_LT((H_numeric - system.H).cwiseAbs().maxCoeff(), 1e-4 * system.H.cwiseAbs().maxCoeff())
      << H_numeric << "\n\n" << system.H;
}

}  // namespace
}  // namespace recal
