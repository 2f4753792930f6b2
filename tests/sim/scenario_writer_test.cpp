#include "recal/sim/scenario_writer.hpp"

#include <gtest/gtest.h>

#include "recal/io/recording.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "support/test_data.hpp"

namespace recal::sim {
namespace {

TEST(ScenarioWriter, RecordingsReadBackWithTheirGroundTruth) {
  ScenarioSpec spec = scenario_spec("full", "", 2);
  spec.frames = 2;
  const ScenarioResult r = run_scenario(load_scene(spec.scene), spec);
  const recal::testing::TempDir dir;
  write_scenario(r, dir.path());

  for (const char* name : {"reference", "current"}) {
    const SimulatedRecording& expected = std::string(name) == "reference" ? r.reference : r.current;
    const RecordingReader reader(dir / name);
    ASSERT_EQ(reader.frame_count(), 2u);
    EXPECT_TRUE(reader.has_ir());
    EXPECT_TRUE(reader.calibration().T_world_camera.isApprox(expected.calibration.T_world_camera));
    ASSERT_TRUE(reader.calibration().workspace_world.has_value());
    const std::optional<GroundTruth> truth = reader.ground_truth();
    ASSERT_TRUE(truth.has_value());
    EXPECT_EQ(truth->scenario["name"], "full");
    for (int k = 0; k < 2; ++k) {
      const Frame frame = reader.read_frame(k);
      EXPECT_EQ(frame.depth.pixels, expected.frames[static_cast<std::size_t>(k)].frame.depth.pixels);
      EXPECT_EQ(frame.ir->pixels, expected.frames[static_cast<std::size_t>(k)].frame.ir->pixels);
      const FrameTruth* t = truth->find(k);
      ASSERT_NE(t, nullptr);
      EXPECT_TRUE(t->T_world_camera.isApprox(expected.frames[static_cast<std::size_t>(k)].truth.T_world_camera, 1e-9));
      ASSERT_TRUE(t->people_mask.has_value());
      EXPECT_TRUE(std::filesystem::exists(dir / name / *t->people_mask));
    }
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "scenario.json"));

  const recal::testing::TempDir sequence_dir;
  write_sequence(r, sequence_dir.path());
  const RecordingReader sequence(sequence_dir.path());
  EXPECT_EQ(sequence.frame_count(), 4u);
  EXPECT_EQ(sequence.ground_truth()->scenario["change_at_frame"], 2);
}

}  // namespace
}  // namespace recal::sim
