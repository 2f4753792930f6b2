#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

using testing::frames_of;

struct Stream {
  sim::ScenarioResult scenario;
  std::shared_ptr<const ReferenceModel> reference;
};

Stream make_stream(const std::string& name, const std::string& variant, int frames, std::uint64_t seed) {
  sim::ScenarioSpec spec = sim::scenario_spec(name, variant, seed);
  spec.frames = frames;
  Stream s;
  s.scenario = sim::run_scenario(sim::builtin_scene(spec.scene), spec);
  ReferenceOptions options;
  options.prepare_keypoints = false;
  s.reference = std::make_shared<const ReferenceModel>(s.scenario.reference.calibration,
                                                 std::vector<Frame>{s.scenario.reference.frames[0].frame}, options);
  return s;
}

// People walking and reaching over the bench are not a bump.
TEST(BumpMonitor, PeopleMovingAreNoFalseAlarm) {
  const Stream s = make_stream("people", "", 8, 21);
  BumpMonitor monitor(s.reference);
  for (const auto& f : s.scenario.current.frames) {
    const MonitorObservation o = monitor.observe(f.frame);
    EXPECT_FALSE(o.moved) << "frame " << o.frame_index << ": " << o.translation_m * 1e3 << " mm, " << o.rotation_deg
                          << " deg, z " << o.z_score;
    EXPECT_FALSE(o.event);
    EXPECT_NE(o.state, MonitorState::kMoved);
  }
}

// A 2 mm / 0.1 degree bump is confirmed within 3 frames, then the scene settles and asks for recalibration.
TEST(BumpMonitor, SmallBumpIsConfirmedWithinThreeFramesAndSettles) {
  const Stream s = make_stream("camera-bump", "tx=0.002,rz_deg=0.1", 5, 4);
  BumpMonitor monitor(s.reference);
  EXPECT_GT(monitor.samples(), 5000u);
  int confirmed_at = -1, settled_at = -1;
  for (std::size_t k = 0; k < s.scenario.current.frames.size(); ++k) {
    const MonitorObservation o = monitor.observe(s.scenario.current.frames[k].frame);
    EXPECT_TRUE(o.moved) << "frame " << k;
    if (o.event) confirmed_at = static_cast<int>(k);
    if (o.state == MonitorState::kSettled && settled_at < 0) settled_at = static_cast<int>(k);
  }
  ASSERT_GE(confirmed_at, 0);
  EXPECT_LE(confirmed_at, 2);
  EXPECT_GT(settled_at, confirmed_at);
}

TEST(BumpMonitor, TheReferenceItselfIsStatic) {
  const Stream s = make_stream("static", "", 3, 2);
  BumpMonitor monitor(s.reference);
  for (const auto& f : s.scenario.current.frames) {
    const MonitorObservation o = monitor.observe(f.frame);
    EXPECT_EQ(o.state, MonitorState::kStatic);
    EXPECT_LT(o.translation_m, 0.0005);
  }
}

// A camera sliding 5 cm along the floor, bench top and wall leaves their depth almost as it was (and is too far for
// the linear estimate); the IR texture moves with it. The same texture under half the IR gain has not moved.
TEST(BumpMonitor, ASlideAlongThePlanesIsSeenInTheIrTexture) {
  const Stream slide = make_stream("camera-bump", "tx=0.05", 1, 4);
  BumpMonitor slide_monitor(slide.reference);
  const MonitorObservation moved = slide_monitor.observe(slide.scenario.current.frames[0].frame);
  EXPECT_TRUE(moved.moved) << moved.changed_texture_tiles << " of " << moved.textured_tiles << " textured tiles";
  EXPECT_GT(moved.changed_texture_tiles, moved.textured_tiles / 2);

  const Stream gain = make_stream("ir-gain", "0.5", 2, 4);
  BumpMonitor gain_monitor(gain.reference);
  for (const auto& f : gain.scenario.current.frames) {
    const MonitorObservation o = gain_monitor.observe(f.frame);
    EXPECT_FALSE(o.moved) << o.changed_texture_tiles << " of " << o.textured_tiles << " textured tiles";
    EXPECT_LT(o.changed_texture_tiles, o.textured_tiles / 4);
  }
}

TEST(BumpMonitor, AnAllInvalidFrameIsOccludedNotMoved) {
  const Stream s = make_stream("static", "", 1, 2);
  BumpMonitor monitor(s.reference);
  Frame blank = s.scenario.current.frames[0].frame;
  std::fill(blank.depth.pixels.begin(), blank.depth.pixels.end(), 0);
  const MonitorObservation o = monitor.observe(blank);
  EXPECT_EQ(o.state, MonitorState::kOccluded);
  EXPECT_FALSE(o.moved);
  Frame small;
  small.depth = DepthImage(10, 10, 1000);
  EXPECT_THROW(monitor.observe(small), Error);
}

}  // namespace
}  // namespace recal
