// Keypoints on the simulator's Kinect v2 IR: the study's phase-3 cases (filled bench, sensor moved) solved by recal's
// keypoint registration, and the tone map's invariance to the IR gain.

#include <gtest/gtest.h>

#include <functional>
#include <opencv2/imgproc.hpp>

#include "recal/core/pose.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/features/tone_map.hpp"
#include "recal/sim/scenario.hpp"

namespace recal {
namespace {

struct StudyCase {
  std::string scenario, variant;
};

class StudyKeypointCases : public ::testing::TestWithParam<StudyCase> {};

// The study judged these by eye and got 11 of 12 right with ICP on SURF keypoints; with descriptor matches or flow
// tracks and RANSAC every case comes back within millimetres of the true motion.
TEST_P(StudyKeypointCases, RecalsKeypointRegistrationFindsTheTrueMotion) {
  const StudyCase& c = GetParam();
  const sim::ScenarioResult scenario = sim::make_scenario(c.scenario, c.variant, 1);
  const Frame& reference = scenario.reference.frames.at(0).frame;
  const Frame& current = scenario.current.frames.at(0).frame;
  for (const std::string spec : {"orb", "surf"}) {
    for (const CorrespondenceSource source : {CorrespondenceSource::kDescriptorMatches, CorrespondenceSource::kFlowTracks}) {
      SCOPED_TRACE(spec + " " + to_string(source));
      KeypointRegistrationOptions options;
      options.features = parse_feature_config(spec);
      options.source = source;
      const KeypointRegistration registration(options);
      const KeypointRegistrationResult result = registration.estimate(
          registration.prepare(reference, scenario.reference.calibration), current, scenario.current.calibration);
      ASSERT_TRUE(result.ok()) << to_string(result.status);
      EXPECT_LT(translation_distance_m(result.T_reference_current, scenario.T_reference_current), 0.01);
      EXPECT_LT(rad_to_deg(rotation_distance_rad(result.T_reference_current, scenario.T_reference_current)), 0.4);
      EXPECT_GE(result.inlier_count(), 20);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Study, StudyKeypointCases,
                         ::testing::Values(StudyCase{"keypoints-x", "10"}, StudyCase{"keypoints-x", "20"},
                                           StudyCase{"keypoints-rotation", "large"},
                                           StudyCase{"keypoints-xy", "20"}, StudyCase{"keypoints-z", "11"},
                                           StudyCase{"people", ""}, StudyCase{"ir-gain", ""}));

// The percentiles follow the image, so a change of IR gain (exposure, an ageing emitter) changes the 8-bit image the
// detectors see hardly more than the sensor noise of a second frame does; a fixed scaling changes with the gain.
TEST(SimulatorIr, ToneMapIsInvariantToTheIrGain) {
  const sim::ScenarioResult gain = sim::make_scenario("ir-gain", "", 2);
  const sim::ScenarioResult unchanged = sim::make_scenario("static", "", 2);
  ASSERT_NE(gain.spec.ir_gain_current, 1.0);
  ASSERT_EQ(unchanged.spec.ir_gain_current, 1.0);
  auto difference = [](const sim::ScenarioResult& s, const std::function<cv::Mat(const IrImage&)>& map) {
    cv::Mat d;
    cv::absdiff(map(*s.reference.frames.at(0).frame.ir), map(*s.current.frames.at(0).frame.ir), d);
    return cv::mean(d)[0];
  };
  const auto tone = [](const IrImage& ir) { return tone_map(cv_view(ir), default_tone_map("orb")); };
  const auto fixed = [](const IrImage& ir) {
    cv::Mat out;
    cv_view(ir).convertTo(out, CV_8U, 1.0 / 32);
    return out;
  };
  EXPECT_LT(difference(gain, tone), 1.25 * difference(unchanged, tone));
  EXPECT_GT(difference(gain, fixed), 2.0 * difference(unchanged, fixed));
}

}  // namespace
}  // namespace recal
