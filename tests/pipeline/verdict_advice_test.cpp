#include <gtest/gtest.h>

#include <set>

#include "recal/pipeline/verdict_advice.hpp"

namespace recal {
namespace {

const RejectReason kRejections[] = {
    RejectReason::kTooFewPoints, RejectReason::kCoarseFailed, RejectReason::kNotConverged,
    RejectReason::kDegenerate,   RejectReason::kLowOverlap,   RejectReason::kDisagreement,
    RejectReason::kHighResidual, RejectReason::kUncertain,    RejectReason::kMotionTooLarge,
};

// Every rejection leads somewhere: one sentence of its own, which a person can act on.
TEST(VerdictAdvice, EveryRejectionHasANextStepOfItsOwnInOneSentence) {
  std::set<std::string> seen;
  for (RejectReason reason : kRejections) {
    const std::string step = next_step(reason);
    SCOPED_TRACE(to_string(reason) + ": " + step);
    ASSERT_GT(step.size(), 40u);
    EXPECT_TRUE(std::isupper(static_cast<unsigned char>(step.front())));
    EXPECT_EQ(step.back(), '.');
    EXPECT_EQ(step.find(". "), std::string::npos);  // one sentence
    EXPECT_TRUE(seen.insert(step).second);
  }
  EXPECT_EQ(next_step(RejectReason::kNone), "");
}

// The ones a setting or a command answers name it.
TEST(VerdictAdvice, NextStepsNameTheFlagOrCommandThatHelps) {
  EXPECT_NE(next_step(RejectReason::kCoarseFailed).find("--init"), std::string::npos);
  EXPECT_NE(next_step(RejectReason::kCoarseFailed).find("workspace_world"), std::string::npos);
  EXPECT_NE(next_step(RejectReason::kNotConverged).find("recal monitor"), std::string::npos);
  EXPECT_NE(next_step(RejectReason::kUncertain).find("--reference-frames"), std::string::npos);
  EXPECT_NE(next_step(RejectReason::kMotionTooLarge).find("recal calibration set"), std::string::npos);
}

}  // namespace
}  // namespace recal
