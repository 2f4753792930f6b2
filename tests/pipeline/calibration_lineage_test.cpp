#include "recal/pipeline/calibration_lineage.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/sim/scenario.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

const std::string kFrames = "fnv1a64:00000000000000aa";
const std::string kOtherFrames = "fnv1a64:00000000000000bb";

Calibration at(double x_m) {
  Calibration c;
  c.T_world_camera.translation() = Eigen::Vector3d(x_m, 0.2, 1.4);
  return c;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationLineage, ACalibrationNeverRecalibratedIsAnchoredAtItsOwnPose) {
  const Calibration own = at(0.1);
  const Calibration anchored = anchored_calibration({&own, "ref/calibration.json", false}, std::nullopt, kFrames);
  ASSERT_TRUE(anchored.reference.has_value());
  EXPECT_EQ(anchored.reference->T_world_camera.matrix(), own.T_world_camera.matrix());
  EXPECT_EQ(anchored.reference->frame_checksum, kFrames);
  EXPECT_EQ(anchored.T_world_camera.matrix(), own.T_world_camera.matrix());
}

TEST(CalibrationLineage, ARecalibratedCalibrationComposesFromItsAnchorNotItsPose) {
  Calibration own = at(0.1);
  const Calibration anchored = anchored_calibration({&own, "ref/calibration.json", false}, std::nullopt, kFrames);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.translation() = Eigen::Vector3d(-0.0097, 0, 0);
  const Calibration first = updated_calibration(anchored, anchored.T_world_camera * motion, {});
  // The written calibration, read back as the reference's own: the same anchor, so the same pose again.
  const Calibration again = anchored_calibration({&first, "ref/calibration.json", true}, std::nullopt, kFrames);
  EXPECT_EQ(again.T_world_camera.matrix(), own.T_world_camera.matrix());
  const Calibration second = updated_calibration(again, again.T_world_camera * motion, {});
  EXPECT_EQ(second.T_world_camera.matrix(), first.T_world_camera.matrix());
  ASSERT_TRUE(second.recalibration.has_value());
  EXPECT_LT(translation_distance_m(second.recalibration->T_reference_current, motion), 1e-15);
}

TEST(CalibrationLineage, AnAnchorNamingOtherFramesIsRefusedUnlessTheReferenceWasRecaptured) {
  Calibration own = at(0.1);
  own.reference = ReferenceAnchor{at(0.0).T_world_camera, kOtherFrames};
  const CalibrationSource source{&own, "ref/calibration.json", true};
  const std::string message = message_of([&] { anchored_calibration(source, std::nullopt, kFrames); });
  EXPECT_NE(message.find("ref/calibration.json"), std::string::npos) << message;
  EXPECT_NE(message.find("re-captured"), std::string::npos) << message;
  const Calibration recaptured = anchored_calibration(source, std::nullopt, kFrames, ReferenceCapture::kRecaptured);
  EXPECT_EQ(recaptured.reference->T_world_camera.matrix(), own.T_world_camera.matrix());
  EXPECT_EQ(recaptured.reference->frame_checksum, kFrames);
}

TEST(CalibrationLineage, AFileARecalibrationReplacedWithoutAnAnchorIsRefused) {
  const Calibration own = at(0.1);
  const std::string message =
      message_of([&] { anchored_calibration({&own, "ref/calibration.json", true}, std::nullopt, kFrames); });
  EXPECT_NE(message.find("calibration_history"), std::string::npos) << message;
}

TEST(CalibrationLineage, AGivenCalibrationMustAgreeWithTheReferenceAboutTheCapturePose) {
  const Calibration own = at(0.1);
  const CalibrationSource recording{&own, "ref/calibration.json", false};
  Calibration same = at(0.1);
  same.workspace_world = AlignedBox{Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1)};
  const Calibration agreed =
      anchored_calibration(recording, CalibrationSource{&same, "cell.json", false}, kFrames);
  EXPECT_TRUE(agreed.workspace_world.has_value());  // the given file's fields

  const Calibration moved = at(0.1 + 0.0097);
  const std::string message =
      message_of([&] { anchored_calibration(recording, CalibrationSource{&moved, "cell.json", false}, kFrames); });
  EXPECT_NE(message.find("cell.json"), std::string::npos) << message;
  EXPECT_NE(message.find("9.700 mm"), std::string::npos) << message;
  // A recalibrated file whose anchor is the reference's capture pose agrees, whatever its T_world_camera.
  Calibration recalibrated = moved;
  recalibrated.reference = ReferenceAnchor{own.T_world_camera, kFrames};
  EXPECT_EQ(anchored_calibration(recording, CalibrationSource{&recalibrated, "cell.json", true}, kFrames)
                .T_world_camera.matrix(),
            own.T_world_camera.matrix());
}

TEST(CalibrationLineage, AGivenCalibrationAnchoredOnTheseFramesSpeaksForAStaleRecordingFile) {
  Calibration stale = at(0.3);
  stale.reference = ReferenceAnchor{at(0.0).T_world_camera, kOtherFrames};
  Calibration given = at(0.2);
  given.reference = ReferenceAnchor{at(0.1).T_world_camera, kFrames};
  const Calibration anchored = anchored_calibration({&stale, "ref/calibration.json", true},
                                                    CalibrationSource{&given, "cell.json", true}, kFrames);
  EXPECT_EQ(anchored.T_world_camera.matrix(), at(0.1).T_world_camera.matrix());
}

// Through the library as an application embeds it: three recalibrations of the same frame, each written and read
// back as the next one's calibration, give the same calibration.
TEST(CalibrationLineage, ThreeRecalibrationsThroughTheLibraryGiveTheSameCalibration) {
  const sim::ScenarioResult s = sim::make_scenario("camera-bump", "x10", 5);
  const std::vector<Frame> reference_frames = testing::frames_of(s.reference);
  const Frame& current = s.current.frames.front().frame;
  Calibration calibration = s.reference.calibration;
  std::optional<Calibration> previous;
  for (int run = 0; run < 3; ++run) {
    const Calibration anchored = anchored_calibration({&calibration, "ref/calibration.json", run > 0}, std::nullopt,
                                                      frame_checksum(reference_frames.front()));
    const ReferenceModel model(anchored, reference_frames, {});
    const RecalibrationResult result = Recalibrator(model).recalibrate(current);
    ASSERT_TRUE(result.accepted) << result.explanation;
    const Calibration updated = updated_calibration(model.calibration(), result.T_world_camera, {});
    if (previous) {
      EXPECT_EQ(updated.T_world_camera.matrix(), previous->T_world_camera.matrix()) << "run " << run;
    }
    EXPECT_LT(translation_distance_m(updated.recalibration->T_reference_current, s.T_reference_current), 1e-3);
    previous = updated;
    calibration = updated;
  }
}

}  // namespace
}  // namespace recal
