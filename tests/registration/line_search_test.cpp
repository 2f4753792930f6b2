// More-Thuente line search (line_search.hpp): the step returned satisfies the strong Wolfe conditions on a quadratic,
// on the test functions of More & Thuente (1994, sec. 5) and along the score of a real NDT cell; the step bound and
// the failure outcomes.
#include <gtest/gtest.h>

#include <cmath>

#include "recal/core/error.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/registration/engine/line_search.hpp"
#include "recal/registration/engine/ndt.hpp"
#include "recal/registration/engine/registration_problem.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

// Checks eqs. (1.1) and (1.2) at the step returned with phi evaluated afresh there.
void expect_strong_wolfe(const LineSearchFunction& phi, double value0, double slope0, const LineSearchResult& r,
                         const LineSearchOptions& o, const std::string& what) {
  double value = 0, slope = 0;
  phi(r.step, value, slope);
  EXPECT_EQ(r.outcome, LineSearchOutcome::kStrongWolfe) << what;
  EXPECT_GT(r.step, 0) << what;
  EXPECT_DOUBLE_EQ(r.value, value) << what;
  EXPECT_DOUBLE_EQ(r.slope, slope) << what;
  EXPECT_LE(value, value0 + o.sufficient_decrease * r.step * slope0) << what << " sufficient decrease";
  EXPECT_LE(std::abs(slope), o.curvature * std::abs(slope0)) << what << " curvature";
}

// phi(a) = (a - 3)^2: minimum at 3, phi(0) = 9, phi'(0) = -6.
void quadratic(double a, double& value, double& slope) {
  value = (a - 3) * (a - 3);
  slope = 2 * (a - 3);
}
const LineSearchFunction kQuadratic = quadratic;

TEST(MoreThuenteLineSearch, EndsOnAQuadraticsMinimumWhenTheCurvatureConditionIsTight) {
  // With eta = 0.01 only |a - 3| <= 0.03 is accepted.
  LineSearchOptions o;
  o.curvature = 0.01;
  o.step_max = 100;
  for (double initial : {0.1, 1.0, 2.9, 5.0, 40.0}) {
    const LineSearchResult r = more_thuente_line_search(kQuadratic, 9.0, -6.0, initial, o);
    expect_strong_wolfe(kQuadratic, 9.0, -6.0, r, o, "initial " + std::to_string(initial));
    EXPECT_NEAR(r.step, 3.0, 0.03);
    EXPECT_LE(r.evaluations, 5) << "initial " << initial;
  }
}

TEST(MoreThuenteLineSearch, TakesTheFirstTrialWhenItAlreadySatisfiesBothConditions) {
  LineSearchOptions o;
  o.step_max = 100;
  const LineSearchResult r = more_thuente_line_search(kQuadratic, 9.0, -6.0, 2.0, o);  // |phi'(2)| = 2 <= 0.9 x 6
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.step, 2.0);
  EXPECT_EQ(r.outcome, LineSearchOutcome::kStrongWolfe);
}

TEST(MoreThuenteLineSearch, SatisfiesBothConditionsOnThePapersTestFunctions) {
  // More & Thuente 1994, sec. 5: phi(a) = -a / (a^2 + beta), beta = 2, mu = 1e-3, eta = 0.1 (their Table 1), and
  // phi(a) = (a + beta)^5 - 2 (a + beta)^4, beta = 0.004, mu = eta = 0.1 (Table 2), each from 1e-3, 0.1, 10, 1000.
  const LineSearchFunction f1 = [](double a, double& value, double& slope) {
    const double d = a * a + 2;
    value = -a / d;
    slope = (a * a - 2) / (d * d);
  };
  const LineSearchFunction f2 = [](double a, double& value, double& slope) {
    const double x = a + 0.004;
    value = std::pow(x, 5) - 2 * std::pow(x, 4);
    slope = 5 * std::pow(x, 4) - 8 * std::pow(x, 3);
  };
  struct Case {
    const LineSearchFunction* phi;
    double mu, eta;
  };
  for (const Case& c : {Case{&f1, 1e-3, 0.1}, Case{&f2, 0.1, 0.1}}) {
    double value0, slope0;
    (*c.phi)(0, value0, slope0);
    ASSERT_LT(slope0, 0);
    for (double initial : {1e-3, 1e-1, 1e1, 1e3}) {
      LineSearchOptions o;
      o.sufficient_decrease = c.mu;
      o.curvature = c.eta;
      o.step_max = 1e4;
      o.max_evaluations = 20;
      const LineSearchResult r = more_thuente_line_search(*c.phi, value0, slope0, initial, o);
      expect_strong_wolfe(*c.phi, value0, slope0, r, o, "initial " + std::to_string(initial));
      EXPECT_LE(r.evaluations, 12) << "initial " << initial;
    }
  }
}

TEST(MoreThuenteLineSearch, StopsAtTheStepBoundWhileTheFunctionStillFalls) {
  LineSearchOptions o;
  o.curvature = 0.1;
  o.step_max = 0.5;
  const LineSearchResult r = more_thuente_line_search(kQuadratic, 9.0, -6.0, 0.2, o);
  EXPECT_EQ(r.outcome, LineSearchOutcome::kStepMax);
  EXPECT_EQ(r.step, 0.5);
  EXPECT_LE(r.value, 9.0 + o.sufficient_decrease * 0.5 * -6.0);
}

TEST(MoreThuenteLineSearch, TakesNoStepAlongAnAscentDirectionAndRejectsBadOptions) {
  const LineSearchResult r = more_thuente_line_search(kQuadratic, 9.0, 0.0, 1.0, LineSearchOptions{});
  EXPECT_EQ(r.outcome, LineSearchOutcome::kNotDescent);
  EXPECT_EQ(r.step, 0.0);
  EXPECT_EQ(r.evaluations, 0);
  LineSearchOptions bad;
  bad.curvature = bad.sufficient_decrease / 2;  // eta must not be below mu
  EXPECT_THROW(more_thuente_line_search(kQuadratic, 9.0, -6.0, 1.0, bad), Error);
  bad = LineSearchOptions{};
  bad.step_max = 0;
  EXPECT_THROW(more_thuente_line_search(kQuadratic, 9.0, -6.0, 1.0, bad), Error);
}

TEST(MoreThuenteLineSearch, SatisfiesBothConditionsAlongTheScoreOfARealNdtCell) {
  RECAL_SHARED_DATA_OR_SKIP(file, "pcl_bunny/bunny.pcd");
  const PointCloud bunny = read_point_cloud(file);
  const RegistrationProblem problem(bunny, bunny, ProblemAttributes{});
  NdtOptions options;
  options.resolution_m = 0.05;
  const NdtVoxelMap map(problem.target(), options);
  ASSERT_GT(map.size(), 0u);
  const NdtScoreConstants constants = ndt_score_constants(options.outlier_ratio, options.resolution_m);
  // The cell with the most bunny points near its mean, and those points moved off it by 1 cm and 4 degrees.
  std::uint32_t cell = 0;
  std::size_t most = 0;
  for (std::uint32_t k = 0; k < map.size(); ++k) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < problem.target().size(); ++i) {
      count += (problem.target().point(i) - map.mean(k)).norm() < 0.02;
    }
    if (count > most) {
      most = count;
      cell = k;
    }
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < problem.target().size(); ++i) {
    if ((problem.target().point(i) - map.mean(cell)).norm() < 0.02) points.push_back(problem.target().point(i));
  }
  ASSERT_GE(points.size(), 5u);
  const Eigen::Isometry3d T = make_pose(Eigen::Vector3d(1, -2, 0.5).normalized(), deg_to_rad(4.0),
                                        Eigen::Vector3d(0.007, -0.005, 0.005));
  auto score_at = [&](const Eigen::Isometry3d& X, double& f, Vector6d& g) {
    f = 0;
    g.setZero();
    for (const Eigen::Vector3d& x : points) {
      double fk;
      Vector6d gk;
      Matrix6d Hk;
      ndt_point_score(X, x, map.mean(cell), map.information(cell), constants, fk, gk, Hk);
      f += fk;
      g += gk;
    }
  };
  double value0;
  Vector6d gradient0;
  score_at(T, value0, gradient0);
  // Steepest descent, unit length in xi: a direction whose step length the search has to find.
  const Vector6d u = -gradient0.normalized();
  const LineSearchFunction phi = [&](double alpha, double& value, double& slope) {
    Vector6d g;
    score_at(se3_exp(alpha * u) * T, value, g);
    slope = g.dot(u);
  };
  LineSearchOptions o;
  o.curvature = 0.1;
  o.step_max = 1.0;
  const LineSearchResult r = more_thuente_line_search(phi, value0, gradient0.dot(u), 1e-3, o);
  expect_strong_wolfe(phi, value0, gradient0.dot(u), r, o, "NDT cell");
  EXPECT_LT(r.value, value0);
}

}  // namespace
}  // namespace recal
