// The six convergence criteria on hand-built sequences, and the loop stopping with the right one on divergence,
// oscillation and lost correspondences.
#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/registration/engine/kd_tree_associator.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/registration.hpp"
#include "recal/registration/engine/registration_loop.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

Eigen::Isometry3d shifted(double x_m, double yaw_deg = 0) {
  return make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(yaw_deg), Eigen::Vector3d(x_m, 0, 0));
}

ConvergenceCriteria only_max_iterations(int n) {
  ConvergenceCriteria c;
  c.max_iterations = n;
  c.translation_epsilon_m.reset();
  c.rotation_epsilon_deg.reset();
  return c;
}

TEST(Convergence, MaxIterations) {
  ConvergenceMonitor m(only_max_iterations(3), Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.check(1, shifted(0), shifted(0.1), 1.0), StopCriterion::kNone);
  EXPECT_EQ(m.check(2, shifted(0.1), shifted(0.2), 1.0), StopCriterion::kNone);
  EXPECT_EQ(m.check(3, shifted(0.2), shifted(0.3), 1.0), StopCriterion::kMaxIterations);
}

TEST(Convergence, AbsoluteMse) {
  ConvergenceCriteria c = only_max_iterations(100);
  c.absolute_mse_m2 = 1e-4;
  ConvergenceMonitor m(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.check(1, shifted(0), shifted(0.01), 2e-4), StopCriterion::kNone);
  EXPECT_EQ(m.check(2, shifted(0.01), shifted(0.02), 1e-4), StopCriterion::kAbsoluteMse);
}

TEST(Convergence, AbsoluteTransformationGuardsAgainstDivergence) {
  ConvergenceCriteria c = only_max_iterations(100);
  c.max_translation_from_initial_m = 0.05;
  c.max_rotation_from_initial_deg = 10;
  ConvergenceMonitor m(c, shifted(1.0));
  EXPECT_EQ(m.check(1, shifted(1.0), shifted(1.04), 1.0), StopCriterion::kNone);
  EXPECT_EQ(m.check(2, shifted(1.04), shifted(1.06), 1.0), StopCriterion::kAbsoluteTransformation);
  ConvergenceMonitor r(c, shifted(0));
  EXPECT_EQ(r.check(1, shifted(0), shifted(0, 11), 1.0), StopCriterion::kAbsoluteTransformation);
  // It wins over every convergence criterion that holds at the same time.
  c.absolute_mse_m2 = 10.0;
  ConvergenceMonitor both(c, shifted(0));
  EXPECT_EQ(both.check(1, shifted(0), shifted(0.2), 1.0), StopCriterion::kAbsoluteTransformation);
}

TEST(Convergence, RelativeTransformationNeedsBothTranslationAndRotationSmall) {
  ConvergenceCriteria c = only_max_iterations(100);
  c.translation_epsilon_m = 1e-4;
  c.rotation_epsilon_deg = 0.01;
  ConvergenceMonitor m(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.check(1, shifted(0), shifted(5e-5, 0.02), 1.0), StopCriterion::kNone);  // rotation too large
  EXPECT_EQ(m.check(2, shifted(0), shifted(2e-4, 0.001), 1.0), StopCriterion::kNone);  // translation too large
  EXPECT_EQ(m.check(3, shifted(0), shifted(5e-5, 0.005), 1.0), StopCriterion::kRelativeTransformation);
}

TEST(Convergence, RelativeMse) {
  ConvergenceCriteria c = only_max_iterations(100);
  c.relative_mse = 1e-3;
  ConvergenceMonitor m(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.check(1, shifted(0), shifted(0.01), 1.0), StopCriterion::kNone);  // no previous MSE yet
  EXPECT_EQ(m.check(2, shifted(0.01), shifted(0.02), 0.9), StopCriterion::kNone);
  EXPECT_EQ(m.check(3, shifted(0.02), shifted(0.03), 0.8995), StopCriterion::kRelativeMse);
}

TEST(Convergence, MaxSimilarIterationsCatchesOscillation) {
  ConvergenceCriteria c = only_max_iterations(100);
  c.max_similar_iterations = 3;
  ConvergenceMonitor m(c, Eigen::Isometry3d::Identity());
  // MSE falls, then swings between 0.5 and 0.6 without beating the best (0.5): three such iterations stop it.
  const double mse[] = {1.0, 0.5, 0.6, 0.5, 0.6};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(m.check(k + 1, shifted(0.1 * k), shifted(0.1 * (k + 1)), mse[k]), StopCriterion::kNone) << k;
  }
  EXPECT_EQ(m.check(5, shifted(0.4), shifted(0.5), mse[4]), StopCriterion::kMaxSimilarIterations);
}

TEST(Convergence, ANarrowTwoCycleEndsAsConvergedOscillation) {
  // The pairs alternate between two sets near the optimum: the estimate swings between two poses 40 micrometres and
  // 0.0005 degrees apart, every update above the relative transformation epsilons (1e-5 m, 1e-3 deg by default).
  const ConvergenceCriteria defaults;
  ConvergenceMonitor m(defaults, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d a = shifted(0.01, 0.0);
  const Eigen::Isometry3d b = shifted(0.01004, 0.0005);
  EXPECT_EQ(m.check(1, Eigen::Isometry3d::Identity(), a, 1.0), StopCriterion::kNone);
  EXPECT_EQ(m.check(2, a, b, 0.5), StopCriterion::kNone);
  EXPECT_EQ(m.check(3, b, a, 0.5), StopCriterion::kNone);  // back where it was two iterations before: once
  EXPECT_EQ(m.check(4, a, b, 0.5), StopCriterion::kMaxSimilarIterations);  // twice in a row
  // A drift that keeps going in one direction never returns and is not a cycle.
  ConvergenceMonitor drift(defaults, Eigen::Isometry3d::Identity());
  for (int k = 1; k <= 10; ++k) {
    EXPECT_EQ(drift.check(k, shifted(4e-5 * (k - 1)), shifted(4e-5 * k), 0.5), StopCriterion::kNone) << k;
  }
}

TEST(Convergence, AWideSwingOrSwitchedOffCycleTestRunsOn) {
  ConvergenceCriteria c;
  c.max_iterations = 8;
  ConvergenceMonitor wide(c, Eigen::Isometry3d::Identity());  // 2 cm apart: no optimum, the swing is the error
  ConvergenceCriteria off = c;
  off.cycle_iterations.reset();
  ConvergenceMonitor switched_off(off, Eigen::Isometry3d::Identity());
  ConvergenceCriteria no_epsilons = only_max_iterations(8);  // the fixed-budget setting: every test off
  ConvergenceMonitor fixed_budget(no_epsilons, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d a = shifted(0.01), b = shifted(0.03), c1 = shifted(0.01), c2 = shifted(0.01004, 0.0005);
  for (int k = 1; k <= 8; ++k) {
    const StopCriterion expected = k == 8 ? StopCriterion::kMaxIterations : StopCriterion::kNone;
    EXPECT_EQ(wide.check(k, k % 2 ? a : b, k % 2 ? b : a, 0.5), expected) << k;
    EXPECT_EQ(switched_off.check(k, k % 2 ? c1 : c2, k % 2 ? c2 : c1, 0.5), expected) << k;
    EXPECT_EQ(fixed_budget.check(k, k % 2 ? c1 : c2, k % 2 ? c2 : c1, 0.5), expected) << k;
  }
}

TEST(Convergence, AStepShortInMetresButLongAgainstTheUncertaintyGoesOn) {
  ConvergenceCriteria c;
  c.step_epsilon_sigma = 0.1;
  // 5 um and 0.0005 deg, below both epsilons, but half a standard deviation of the estimate: not small yet.
  ConvergenceMonitor m(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.check(1, shifted(0), shifted(5e-6, 5e-4), 1e-6, 0.5), StopCriterion::kNone);
  EXPECT_EQ(m.check(2, shifted(5e-6, 5e-4), shifted(6e-6, 5.5e-4), 1e-6, 0.05), StopCriterion::kRelativeTransformation);
  // Short against the uncertainty but not in metres: the epsilons still have their say.
  ConvergenceMonitor long_step(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(long_step.check(1, shifted(0), shifted(1e-3), 1e-6, 0.01), StopCriterion::kNone);
  // Pairs that agree to better than 1 um RMS (an exact copy) leave no noise to measure a step against.
  ConvergenceMonitor exact(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(exact.check(1, shifted(0), shifted(5e-6), 1e-14, 3.0), StopCriterion::kRelativeTransformation);
  // Unset, the default: the step's length in standard deviations is not looked at.
  ConvergenceMonitor off(ConvergenceCriteria{}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(off.check(1, shifted(0), shifted(5e-6), 1e-6, 10.0), StopCriterion::kRelativeTransformation);
}

TEST(Convergence, RejectsSettingsThatCannotWork) {
  ConvergenceCriteria c;
  c.max_iterations = 0;
  EXPECT_THROW(c.validate(), Error);
  c = ConvergenceCriteria{};
  c.max_translation_from_initial_m = -1;
  EXPECT_THROW(c.validate(), Error);
  c = ConvergenceCriteria{};
  c.cycle_iterations = 0;
  EXPECT_THROW(c.validate(), Error);
  c = ConvergenceCriteria{};
  c.step_epsilon_sigma = 0.0;
  EXPECT_THROW(c.validate(), Error);
}

// ---- the loop ----------------------------------------------------------------------------------------------------

struct WorkCell {
  PointCloud source, target;
  Eigen::Isometry3d truth;
};

const WorkCell& work_cell() {
  static const WorkCell cell = [] {
    WorkCell w;
    const Intrinsics K = testing::pinhole_camera(8);
    w.truth = make_pose_rpy(0.0, 0.0, deg_to_rad(2.0), Eigen::Vector3d(0.05, 0.0, 0.0));
    w.target = drop_invalid(testing::render(testing::work_cell_scene(), K, testing::bench_camera()));
    w.source = drop_invalid(testing::render(testing::work_cell_scene(), K, testing::bench_camera() * w.truth));
    return w;
  }();
  return cell;
}

TEST(RegistrationLoop, DivergenceStopsWithTheAbsoluteTransformationCriterion) {
  RegistrationSettings s;
  s.max_correspondence_distance_m = 0.2;
  s.criteria.max_translation_from_initial_m = 0.01;  // the true motion is 5 cm: the estimate must leave this bound
  const RegistrationResult r = register_clouds(work_cell().source, work_cell().target, s);
  EXPECT_EQ(r.status, RegistrationStatus::kDiverged);
  EXPECT_EQ(r.criterion, StopCriterion::kAbsoluteTransformation);
  EXPECT_GT(translation_distance_m(r.T_target_source, Eigen::Isometry3d::Identity()), 0.01);
}

TEST(RegistrationLoop, TooFewCorrespondencesIsAStatusNotAnException) {
  RegistrationSettings s;
  s.max_correspondence_distance_m = 0.01;
  const Eigen::Isometry3d far_away = shifted(5.0);
  const RegistrationResult r = register_clouds(work_cell().source, work_cell().target, s, far_away);
  EXPECT_EQ(r.status, RegistrationStatus::kTooFewCorrespondences);
  EXPECT_EQ(r.criterion, StopCriterion::kTooFewCorrespondences);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.T_target_source.isApprox(far_away));  // the pose is left where it was, never invented
  const RegistrationResult empty = register_clouds(PointCloud{}, work_cell().target, s);
  EXPECT_EQ(empty.status, RegistrationStatus::kTooFewCorrespondences);
}

// A model that scripts the estimate's path instead of fitting the pairs, so that what is tested is the loop's
// criteria. Each is also a method the loop was never told about: a piece, and nothing else.
class ScriptedModel : public ResidualModel {
 public:
  ProblemAttributes attributes() const override { return {}; }
  void residual_sizes(const RegistrationProblem&, const Eigen::Isometry3d&, const Correspondences& pairs, int,
                      std::vector<double>& sizes) const override {
    sizes.assign(pairs.size(), 0.0);
  }
};

// Overshoots: every update jumps to the mirror pose, so the estimate swings between two poses forever.
class SwingingModel final : public ScriptedModel {
 public:
  explicit SwingingModel(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) : a_(a), b_(b) {}
  std::string name() const override { return "swinging"; }
  void linearise(const RegistrationProblem&, const Eigen::Isometry3d&, const Correspondences& pairs,
                 const std::vector<double>&, int, LinearSystem& system) const override {
    system = LinearSystem{};
    system.num_pairs = pairs.count_matched();
  }
  bool update(const RegistrationProblem&, const Eigen::Isometry3d& T, const LinearSystem&, const Correspondences&,
              const std::vector<double>&, int, Eigen::Isometry3d& T_next) const override {
    T_next = T.isApprox(a_) ? b_ : a_;
    return true;
  }

 private:
  Eigen::Isometry3d a_, b_;
};

TEST(RegistrationLoop, OscillationStopsWithTheSimilarIterationsCriterion) {
  const PointToPlaneModel attributes_of;
  const RegistrationProblem problem(work_cell().source, work_cell().target, attributes_of.attributes());
  const KdTreeAssociator associator(problem, {0.2, false});
  const Eigen::Isometry3d a = problem.to_centred(work_cell().truth * shifted(0.01));
  const Eigen::Isometry3d b = problem.to_centred(work_cell().truth * shifted(-0.012));
  const SwingingModel model(a, b);
  RegistrationPieces pieces;
  pieces.associator = &associator;
  pieces.model = &model;
  LoopSettings settings;
  settings.criteria.max_iterations = 100;
  settings.criteria.max_similar_iterations = 4;
  settings.keep_trace = true;
  const RegistrationResult r = run_registration_loop(problem, pieces, problem.from_centred(a), settings);
  EXPECT_EQ(r.criterion, StopCriterion::kMaxSimilarIterations);
  EXPECT_LT(r.iterations, 10);
  ASSERT_EQ(static_cast<int>(r.trace.size()), r.iterations);
  // Without the criterion the same run spends its whole budget.
  settings.criteria.max_similar_iterations.reset();
  settings.criteria.max_iterations = 20;
  const RegistrationResult unbounded = run_registration_loop(problem, pieces, problem.from_centred(a), settings);
  EXPECT_EQ(unbounded.criterion, StopCriterion::kMaxIterations);
  EXPECT_EQ(unbounded.status, RegistrationStatus::kMaxIterations);
  EXPECT_EQ(unbounded.iterations, 20);
}

TEST(RegistrationLoop, ANarrowTwoCycleStopsAsConvergedWithTheDefaultCriteria) {
  const PointToPlaneModel attributes_of;
  const RegistrationProblem problem(work_cell().source, work_cell().target, attributes_of.attributes());
  const KdTreeAssociator associator(problem, {0.2, false});
  const Eigen::Isometry3d a = problem.to_centred(work_cell().truth);
  const Eigen::Isometry3d b = problem.to_centred(work_cell().truth * shifted(4e-5, 5e-4));
  const SwingingModel model(a, b);
  RegistrationPieces pieces;
  pieces.associator = &associator;
  pieces.model = &model;
  LoopSettings settings;  // default criteria: no similar-iterations count, relative epsilons 1e-5 m / 1e-3 deg
  settings.criteria.max_iterations = 30;
  const RegistrationResult r = run_registration_loop(problem, pieces, problem.from_centred(a), settings);
  EXPECT_EQ(r.status, RegistrationStatus::kConverged);
  EXPECT_EQ(r.criterion, StopCriterion::kMaxSimilarIterations);
  EXPECT_EQ(r.iterations, 3);  // a -> b -> a -> b: back where it was two iterations before, twice in a row
  EXPECT_LT(translation_distance_m(r.T_target_source, work_cell().truth), 1e-4);
}

// Creeps towards its optimum: every update removes a tenth of the yaw still left, and the information it reports
// pins the yaw to 0.001 degrees (1 sigma), finer than the rotation epsilon. The relative-transformation test alone
// stops once an update turns less than 0.001 degrees, with 0.009 degrees still to go; measured against the pose's
// own uncertainty that update is a whole standard deviation.
class CreepingModel final : public ScriptedModel {
 public:
  CreepingModel(const Eigen::Isometry3d& optimum, double yaw_sigma_rad)
      : optimum_(optimum), yaw_sigma_(yaw_sigma_rad) {}
  std::string name() const override { return "creeping"; }
  // sigma^2 = 2 cost / (residuals - 6) = 1, so the covariance is H^-1: 1 um and 1 urad in every direction but the
  // yaw (rotation about z in the centred frame).
  void linearise(const RegistrationProblem&, const Eigen::Isometry3d&, const Correspondences& pairs,
                 const std::vector<double>&, int, LinearSystem& system) const override {
    system = LinearSystem{};
    Vector6d information = Vector6d::Constant(1e12);
    information(2) = 1.0 / (yaw_sigma_ * yaw_sigma_);
    system.H = information.asDiagonal();
    system.num_residuals = 1006;
    system.cost = 500;
    system.num_pairs = pairs.count_matched();
  }
  bool update(const RegistrationProblem&, const Eigen::Isometry3d& T, const LinearSystem&, const Correspondences&,
              const std::vector<double>&, int, Eigen::Isometry3d& T_next) const override {
    T_next = se3_exp(0.1 * se3_log(optimum_ * T.inverse())) * T;
    return true;
  }

 private:
  Eigen::Isometry3d optimum_;
  double yaw_sigma_;
};

TEST(RegistrationLoop, AStepSmallAgainstThePosesUncertaintyStopsACreepTenTimesCloser) {
  const PointToPlaneModel attributes_of;
  const RegistrationProblem problem(work_cell().source, work_cell().target, attributes_of.attributes());
  const KdTreeAssociator associator(problem, {0.2, false});
  const Eigen::Isometry3d optimum = problem.to_centred(work_cell().truth);
  const Eigen::Isometry3d start =
      make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(1.0), Eigen::Vector3d::Zero()) * optimum;
  const CreepingModel model(optimum, deg_to_rad(1e-3));
  RegistrationPieces pieces;
  pieces.associator = &associator;
  pieces.model = &model;
  LoopSettings settings;
  settings.criteria.max_iterations = 200;
  settings.keep_trace = true;
  auto yaw_left_deg = [&](const RegistrationResult& r) {
    return rad_to_deg(rotation_distance_rad(problem.to_centred(r.T_target_source), optimum));
  };
  const Eigen::Isometry3d initial = problem.from_centred(start);
  const RegistrationResult epsilons_only = run_registration_loop(problem, pieces, initial, settings);
  settings.criteria.step_epsilon_sigma = 0.1;
  const RegistrationResult with_sigma = run_registration_loop(problem, pieces, initial, settings);
  ASSERT_EQ(epsilons_only.criterion, StopCriterion::kRelativeTransformation);
  ASSERT_EQ(with_sigma.criterion, StopCriterion::kRelativeTransformation);
  EXPECT_GT(epsilons_only.trace.back().step_sigma, 0.5);
  EXPECT_LT(with_sigma.trace.back().step_sigma, 0.1);
  EXPECT_GT(yaw_left_deg(epsilons_only), 5e-3);
  EXPECT_LT(yaw_left_deg(with_sigma), 0.1 * yaw_left_deg(epsilons_only));
}

// A floor, a table on legs and three boxes, seen from two views 1 degree apart in yaw about the table, rendered and
// voxelised to 5 cm independently (about 5000 points each), normals estimated as `recal register --voxel 0.05`
// does. Point-to-plane's yaw error there (0.027 deg, 1.6 of its standard deviations) is where its optimum lies on
// such sparse samples: a run with epsilons of 1e-9 and 100 iterations ends at the same yaw, and so does a run that
// also waits for steps below 0.1 sigma, one iteration at most later.
TEST(RegistrationLoop, OnAFiveCentimetreFloorAndTablePairEveryStoppingRuleEndsAtTheOptimum) {
  const testing::Scene scene = testing::floor_table_scene();
  const Intrinsics K = testing::pinhole_camera();
  const Eigen::Isometry3d camera = testing::look_at({0.3, -1.2, 1.0}, {0, 0, -0.2}, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d turned =
      make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(1.0), Eigen::Vector3d::Zero()) * camera;
  const Eigen::Isometry3d truth = camera.inverse() * turned;
  PointCloud target = voxel_grid(drop_invalid(testing::render(scene, K, camera, 0.001, 1)), 0.05f);
  PointCloud source = voxel_grid(drop_invalid(testing::render(scene, K, turned, 0.001, 2)), 0.05f);
  target.normals.clear();
  source.normals.clear();
  const Eigen::Vector3d up = camera.linear().transpose() * Eigen::Vector3d::UnitZ();
  auto yaw_error_deg = [&](const RegistrationResult& r) {
    return rad_to_deg(so3_log((r.T_target_source * truth.inverse()).linear()).dot(up));
  };
  RegistrationSettings s;
  s.keep_trace = true;
  const RegistrationResult epsilons_only = register_clouds(source, target, s);
  s.criteria.step_epsilon_sigma = 0.1;
  const RegistrationResult with_sigma = register_clouds(source, target, s);
  s.criteria.step_epsilon_sigma.reset();
  s.criteria.translation_epsilon_m = 1e-9;
  s.criteria.rotation_epsilon_deg = 1e-9;
  s.criteria.cycle_iterations.reset();
  s.criteria.max_iterations = 100;
  const RegistrationResult long_run = register_clouds(source, target, s);
  EXPECT_EQ(epsilons_only.criterion, StopCriterion::kRelativeTransformation);
  EXPECT_EQ(with_sigma.criterion, StopCriterion::kRelativeTransformation);
  EXPECT_LT(with_sigma.trace.back().step_sigma, 0.1);
  EXPECT_LE(with_sigma.iterations, epsilons_only.iterations + 1);
  EXPECT_NEAR(yaw_error_deg(epsilons_only), yaw_error_deg(long_run), 2e-4);
  EXPECT_NEAR(yaw_error_deg(with_sigma), yaw_error_deg(long_run), 2e-4);
  EXPECT_GT(std::abs(yaw_error_deg(long_run)), 0.01);  // the optimum itself is off: sampling, not stopping
}

TEST(RegistrationLoop, RefusesMissingPieces) {
  const RegistrationProblem problem(work_cell().source, work_cell().target, ProblemAttributes{});
  RegistrationPieces pieces;
  EXPECT_THROW(run_registration_loop(problem, pieces, Eigen::Isometry3d::Identity(), LoopSettings{}), Error);
}

TEST(RegistrationLoop, TheTraceRecordsEveryIteration) {
  RegistrationSettings s;
  s.max_correspondence_distance_m = 0.2;
  s.keep_trace = true;
  const RegistrationResult r = register_clouds(work_cell().source, work_cell().target, s);
  ASSERT_EQ(r.status, RegistrationStatus::kConverged);
  ASSERT_EQ(static_cast<int>(r.trace.size()), r.iterations);
  EXPECT_EQ(r.criterion, StopCriterion::kRelativeTransformation);
  EXPECT_LT(r.trace.back().step_translation_m, s.criteria.translation_epsilon_m.value());
  EXPECT_GT(r.trace.front().mse_m2, r.trace.back().mse_m2);  // eq. (32) falls as the clouds come together
  EXPECT_TRUE(r.trace.back().T_target_source.isApprox(r.T_target_source));
}

}  // namespace
}  // namespace recal
