#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/point_budget.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

using testing::make_pipeline_scenario;
using testing::rotation_error_deg;
using testing::translation_error_m;

Intrinsics camera_of(int width, int height) {
  Intrinsics k = Intrinsics::kinect_v2();
  k.width = width;
  k.height = height;
  return k;
}

TEST(PointBudget, LargerFramesAreReadAtTheLargestPowerOfTwoThatKeepsTheBudget) {
  EXPECT_EQ(sampling_step(camera_of(320, 240)), 1);
  EXPECT_EQ(sampling_step(camera_of(512, 424)), 1);
  EXPECT_EQ(sampling_step(camera_of(640, 576)), 1);
  EXPECT_EQ(sampling_step(camera_of(1024, 846)), 1);  // just under four budgets
  EXPECT_EQ(sampling_step(camera_of(1024, 848)), 2);
  EXPECT_EQ(sampling_step(camera_of(1024, 1024)), 2);
  EXPECT_EQ(sampling_step(camera_of(1280, 720)), 2);
  EXPECT_EQ(sampling_step(camera_of(1280, 1152)), 2);
  EXPECT_EQ(sampling_step(camera_of(4096, 3072)), 4);
}

// Every level keeps its source points per level; only the target starts coarser.
TEST(PointBudget, TheScheduleKeepsTheSourceLevelsAndRaisesTheTargets) {
  RegistrationSettings s;
  s.schedule = {ScheduleLevel(2), ScheduleLevel(0)};
  s.schedule[0].source_pyramid_level = 3;
  const RegistrationSettings same = sampled_schedule(s, 1);
  EXPECT_EQ(same.schedule[1].pyramid_level, 0);
  EXPECT_FALSE(same.schedule[1].source_pyramid_level.has_value());
  const RegistrationSettings read = sampled_schedule(s, 4);
  ASSERT_EQ(read.schedule.size(), 2u);
  EXPECT_EQ(read.schedule[0].pyramid_level, 4);
  EXPECT_EQ(read.schedule[0].source_pyramid_level.value_or(-1), 3);
  EXPECT_EQ(read.schedule[1].pyramid_level, 2);
  EXPECT_EQ(read.schedule[1].source_pyramid_level.value_or(-1), 0);
}

// A frame of the static cell at twice the Kinect's resolution in each direction: every pixel of the 512x424 frame
// becomes a 2x2 block, the intrinsics follow (the same lens, pixels half the size).
struct Enlarged {
  Calibration calibration;
  std::vector<Frame> reference;
  Frame current;
};

template <class Pixel>
Image<Pixel> doubled(const Image<Pixel>& image) {
  Image<Pixel> out(2 * image.width, 2 * image.height);
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) out.at(u, v) = image.at(u / 2, v / 2);
  }
  return out;
}

Frame doubled(const Frame& frame) {
  Frame out = frame;
  out.depth = doubled(frame.depth);
  if (frame.ir) out.ir = doubled(*frame.ir);
  if (frame.color) out.color = doubled(*frame.color);
  return out;
}

Enlarged enlarged(const testing::PipelineScenario& s) {
  Enlarged e;
  e.calibration = s.reference->calibration();
  Intrinsics& k = e.calibration.camera;
  k.width *= 2;
  k.height *= 2;
  k.fx *= 2;
  k.fy *= 2;
  k.cx = 2 * k.cx + 0.5;  // pixel u's centre is at 2u + 0.5 in the enlarged image
  k.cy = 2 * k.cy + 0.5;
  for (const auto& f : s.scenario.reference.frames) e.reference.push_back(doubled(f.frame));
  e.current = doubled(s.current());
  return e;
}

// The read frame is the camera's frame at every step-th pixel, lens distortion included: the same points.
TEST(PointBudget, TheReadFrameBackprojectsToTheFullFramesPointsAtEveryStep) {
  const auto s = make_pipeline_scenario("static", "", 1);
  const Enlarged e = enlarged(s);
  const Backprojector full(e.calibration);
  const FrameSampling sampling(full);
  ASSERT_EQ(sampling.step(), 2);
  Frame storage;
  const Frame& read = sampling.read(e.current, storage);
  PointCloud all, sparse;
  full.backproject(e.current.depth, all);
  sampling.backprojector().backproject(read.depth, sparse);
  ASSERT_EQ(sparse.width, all.width / 2);
  ASSERT_EQ(sparse.height, all.height / 2);
  std::size_t compared = 0;
  for (std::size_t v = 0; v < sparse.height; ++v) {
    for (std::size_t u = 0; u < sparse.width; ++u) {
      const std::size_t i = v * sparse.width + u, j = 2 * v * all.width + 2 * u;
      ASSERT_EQ(sparse.valid[i], all.valid[j]);
      if (!sparse.valid[i]) continue;
      EXPECT_LT((sparse.points[i] - all.points[j]).norm(), 1e-5f);
      ++compared;
    }
  }
  EXPECT_GT(compared, 100000u);
  Frame small;
  small.depth = DepthImage(512, 424, 1000);
  EXPECT_THROW(sampling.read(small, storage), Error);
}

// A bump seen by a camera with four times the pixels is recalibrated as accurately, from as many points as at
// 512x424 (the cost does not grow with the pixels), and the monitor samples as many pixels.
TEST(PointBudget, ABumpAtFourTimesThePixelsIsAcceptedFromTheSameNumberOfPoints) {
  const auto s = make_pipeline_scenario("camera-bump", "x5", 7);
  const RecalibrationResult native = Recalibrator(s.reference).recalibrate(s.current());
  ASSERT_TRUE(native.accepted) << native.explanation;

  const Enlarged e = enlarged(s);
  const auto reference = std::make_shared<const ReferenceModel>(e.calibration, e.reference, ReferenceOptions{});
  const RecalibrationResult r = Recalibrator(reference).recalibrate(e.current);
  ASSERT_TRUE(r.accepted) << to_string(r.reason) << ": " << r.explanation;
  EXPECT_LT(translation_error_m(r.T_reference_current, s.truth()), 0.001);
  EXPECT_LT(rotation_error_deg(r.T_reference_current, s.truth()), 0.05);
  EXPECT_LE(r.translation_bound_m, 1.2 * native.translation_bound_m);
  const double compared = static_cast<double>(r.consistency.compared);
  EXPECT_NEAR(compared, static_cast<double>(native.consistency.compared), 0.1 * compared);
  EXPECT_NEAR(static_cast<double>(r.planar_patches), static_cast<double>(native.planar_patches),
              0.2 * static_cast<double>(native.planar_patches));

  const BumpMonitor at_budget(s.reference), enlarged_monitor(reference);
  EXPECT_NEAR(static_cast<double>(enlarged_monitor.samples()), static_cast<double>(at_budget.samples()),
              0.1 * static_cast<double>(at_budget.samples()));
}

}  // namespace
}  // namespace recal
