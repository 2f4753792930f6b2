// The verdict stage on its own: evidence written by hand, one limit broken at a time. What a user depends on is
// that each limit refuses with its own reason, that the order names the cause rather than a symptom of it, and that
// only evidence within every limit is accepted.
#include "recal/pipeline/verdict.hpp"

#include <gtest/gtest.h>

namespace recal {
namespace {

// A recalibration that passes every limit: converged, 99 % of the depth and every tile agree, bounds of a tenth of
// the default tolerance (1 mm, 0.05 deg), residuals at the noise, a 5 cm motion, no rival.
RecalibrationResult passing_evidence() {
  RecalibrationResult r;
  r.fine.status = RegistrationStatus::kConverged;
  r.fine.inlier_rmse_m = 0.004;
  r.refinement_converged = true;
  r.expected_noise_m = 0.004;
  r.consistency.compared = 40000;
  r.consistency.consistent = 39600;
  r.consistency.near_miss = 400;
  r.consistency.tiles_judged = 100;
  r.consistency.tiles_agreeing = 100;
  r.tolerance = PoseTolerance{};
  r.translation_bound_m = 0.0001;
  r.rotation_bound_deg = 0.005;
  r.without_one_surface_bound_m = 0.0002;
  r.without_one_surface_bound_deg = 0.01;
  r.T_reference_current = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0, 0));
  r.translation_change_m = 0.05;
  r.uncertainty.point = Eigen::Vector3d(0, 0, 1.5);
  r.second_search = true;
  r.second_search_distance_m = 0.0001;
  return r;
}

const VerdictContext kContext{160000, true};  // 40000 compared at stride 4: all of the frame lands

Verdict judged(const RecalibrationResult& r, const VerdictContext& context = kContext) {
  return judge(r, VerdictThresholds{}, context);
}

TEST(Verdict, EvidenceWithinEveryLimitIsAcceptedAndSaysWhy) {
  const Verdict v = judged(passing_evidence());
  EXPECT_TRUE(v.accepted);
  EXPECT_EQ(v.reason, RejectReason::kNone);
  EXPECT_FALSE(v.unchanged);
  EXPECT_NE(v.explanation.find("99.0% of the depth"), std::string::npos) << v.explanation;
  EXPECT_NE(v.explanation.find("+-0.100 mm"), std::string::npos) << v.explanation;
}

TEST(Verdict, AMotionWithinThePosesOwnBoundLeavesTheCalibrationUnchanged) {
  RecalibrationResult r = passing_evidence();
  r.T_reference_current = Eigen::Isometry3d(Eigen::Translation3d(0.00005, 0, 0));  // 0.05 mm < the 0.1 mm bound
  r.translation_change_m = 0.00005;
  const Verdict v = judged(r);
  EXPECT_TRUE(v.accepted);
  EXPECT_TRUE(v.unchanged);
  EXPECT_EQ(v.explanation.rfind("no motion beyond the pose's own uncertainty", 0), 0u) << v.explanation;
}

// Each limit broken alone refuses with its own reason.
TEST(Verdict, EachLimitBrokenAloneRefusesWithItsOwnReason) {
  struct Broken {
    const char* what;
    void (*apply)(RecalibrationResult&);
    RejectReason reason;
  };
  const Broken cases[] = {
      {"out of iterations, refinement unsettled", [](RecalibrationResult& r) { r.refinement_converged = false; },
       RejectReason::kNotConverged},
      {"too few compared points", [](RecalibrationResult& r) { r.consistency.compared = 2000; },
       RejectReason::kLowOverlap},
      {"depth disagrees", [](RecalibrationResult& r) { r.consistency.near_miss = 8000; },
       RejectReason::kDisagreement},
      {"tiles disagree", [](RecalibrationResult& r) { r.consistency.tiles_agreeing = 70; },
       RejectReason::kDisagreement},
      {"the bench fits another pose", [](RecalibrationResult& r) { r.bench_chi_square_increase = 40; },
       RejectReason::kDisagreement},
      {"residuals beyond the noise", [](RecalibrationResult& r) { r.fine.inlier_rmse_m = 0.009; },
       RejectReason::kHighResidual},
      {"translation bound 2 x the tolerance", [](RecalibrationResult& r) { r.translation_bound_m = 0.002; },
       RejectReason::kUncertain},
      {"rotation bound 2 x the tolerance", [](RecalibrationResult& r) { r.rotation_bound_deg = 0.1; },
       RejectReason::kUncertain},
      {"translation bound 20 x the tolerance", [](RecalibrationResult& r) { r.translation_bound_m = 0.02; },
       RejectReason::kDegenerate},
      {"pinned only by one surface", [](RecalibrationResult& r) { r.without_one_surface_bound_m = 0.004; },
       RejectReason::kDegenerate},
      {"a 70 cm motion", [](RecalibrationResult& r) { r.translation_change_m = 0.7; }, RejectReason::kMotionTooLarge},
      {"a rival 5 mm away", [](RecalibrationResult& r) {
         r.second_search_agrees = true;
         r.second_search_distance_m = 0.005;
         r.second_search_consistent_share = 0.98;
       }, RejectReason::kAmbiguous},
  };
  for (const Broken& broken : cases) {
    RecalibrationResult r = passing_evidence();
    broken.apply(r);
    const Verdict v = judged(r);
    EXPECT_FALSE(v.accepted) << broken.what;
    EXPECT_EQ(v.reason, broken.reason) << broken.what << ": " << to_string(v.reason) << ", " << v.explanation;
    EXPECT_FALSE(v.explanation.empty()) << broken.what;
  }
}

// Without an estimate of the motion, a dense stage that did not settle was out of its reach.
TEST(Verdict, AnUnsettledSearchWithoutAnEstimateIsACoarseFailure) {
  RecalibrationResult r = passing_evidence();
  r.fine.status = RegistrationStatus::kDiverged;
  EXPECT_EQ(judged(r, {160000, false}).reason, RejectReason::kCoarseFailed);
  EXPECT_EQ(judged(r, {160000, true}).reason, RejectReason::kNotConverged);
}

// A free direction is the scene's, not the search's: it is named even when the search also ran out.
TEST(Verdict, AFreeDirectionIsNamedBeforeTheSearchThatSlidAlongIt) {
  RecalibrationResult r = passing_evidence();
  r.fine.status = RegistrationStatus::kMaxIterations;
  r.refinement_converged = false;
  r.translation_bound_m = 0.05;
  r.weakest_translation_world = Eigen::Vector3d(-1, 0, 0);
  const Verdict v = judged(r);
  EXPECT_EQ(v.reason, RejectReason::kDegenerate);
  EXPECT_NE(v.explanation.find("translation along (1.00, 0.00, 0.00)"), std::string::npos) << v.explanation;
  // ... but not when the depth disagrees as well: then the pose may simply be wrong.
  r.consistency.near_miss = 8000;
  EXPECT_EQ(judged(r).reason, RejectReason::kNotConverged);
}

// Overlap is counted against what could land: in bench-moved mode, the workspace's pixels.
TEST(Verdict, OverlapIsCountedAgainstThePointsThatCouldLand) {
  RecalibrationResult r = passing_evidence();
  r.consistency.compared = 5000;
  r.consistency.consistent = 4950;
  r.consistency.near_miss = 50;
  EXPECT_EQ(judged(r, {160000, true}).reason, RejectReason::kLowOverlap);  // 12.5 % of the frame
  EXPECT_TRUE(judged(r, {20000, true}).accepted);                        // all of a workspace of 20000 pixels
}

// A second search that ended within twice the tolerance is the same pose, not a rival.
TEST(Verdict, ASecondSearchWithinTwiceTheToleranceIsNoRival) {
  RecalibrationResult r = passing_evidence();
  r.second_search_agrees = true;
  r.second_search_consistent_share = 1.0;
  r.second_search_distance_m = 0.0019;
  EXPECT_TRUE(judged(r).accepted);
  r.second_search_distance_deg = 0.11;
  EXPECT_EQ(judged(r).reason, RejectReason::kAmbiguous);
}

// The tolerance is the evidence's own: a cell that needs 5 mm accepts bounds a 1 mm cell refuses.
TEST(Verdict, BoundsAreHeldAgainstTheToleranceInTheEvidence) {
  RecalibrationResult r = passing_evidence();
  r.translation_bound_m = 0.003;
  r.without_one_surface_bound_m = 0.004;
  EXPECT_EQ(judged(r).reason, RejectReason::kUncertain);
  r.tolerance = PoseTolerance{0.005, 0.25};
  EXPECT_TRUE(judged(r).accepted);
}

}  // namespace
}  // namespace recal
