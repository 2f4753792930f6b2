// The six convergence criteria on hand-built sequences, and the loop stopping with the right one on divergence,
// oscillation and lost correspondences.
#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/registration/kd_tree_associator.hpp"
#include "recal/registration/point_to_plane.hpp"
#include "recal/registration/registration.hpp"
#include "recal/registration/registration_loop.hpp"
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

// A model that overshoots: every update jumps to the mirror pose, so the estimate swings between two poses forever.
// It is also a method the loop was never told about: a piece, and nothing else.
class SwingingModel final : public ResidualModel {
 public:
  explicit SwingingModel(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) : a_(a), b_(b) {}
  std::string name() const override { return "swinging"; }
  ProblemAttributes attributes() const override { return {}; }
  void residual_sizes(const RegistrationProblem&, const Eigen::Isometry3d&, const Correspondences& pairs, int,
                      std::vector<double>& sizes) const override {
    sizes.assign(pairs.size(), 0.0);
  }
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
