#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "recal/pipeline/verdict_advice.hpp"

namespace recal {
namespace {

const RejectReason kRejections[] = {
    RejectReason::kTooFewPoints, RejectReason::kCoarseFailed, RejectReason::kNotConverged,
    RejectReason::kDegenerate,   RejectReason::kLowOverlap,   RejectReason::kDisagreement,
    RejectReason::kHighResidual, RejectReason::kUncertain,    RejectReason::kMotionTooLarge,
    RejectReason::kAmbiguous,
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
  EXPECT_NE(next_step(RejectReason::kDisagreement).find("--mode bench-moved"), std::string::npos);
}

// A person who looks the reason up in the user guide reads there what the CLI printed.
TEST(VerdictAdvice, TheUserGuideHasASectionPerReasonWithItsNextStep) {
  std::ifstream file(std::string(RECAL_SOURCE_DIR) + "/docs/USER_GUIDE.md");
  ASSERT_TRUE(file) << "docs/USER_GUIDE.md";
  std::stringstream text;
  text << file.rdbuf();
  std::string guide;  // lines joined with single spaces, as the sentences are wrapped in the file
  for (const char c : text.str()) {
    const char d = c == '\n' ? ' ' : c;
    if (!(d == ' ' && !guide.empty() && guide.back() == ' ')) guide += d;
  }
  for (RejectReason reason : kRejections) {
    SCOPED_TRACE(to_string(reason));
    const std::size_t section = guide.find("### " + to_string(reason) + " ");
    ASSERT_NE(section, std::string::npos);
    const std::size_t next = guide.find("### ", section + 4);
    EXPECT_NE(guide.substr(section, next - section).find("Next step: " + next_step(reason)), std::string::npos);
  }
}

}  // namespace
}  // namespace recal
