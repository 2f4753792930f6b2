#include <gtest/gtest.h>

#include <vector>

#include "recal/pipeline/bump_monitor.hpp"

namespace recal {
namespace {

// The monitor's move history on its own: frame by frame, whether the frame moved and whether it was quiet.
struct FrameFlags {
  bool moved;
  bool quiet;
};

std::vector<MoveHistory::Step> run(MoveHistory& history, const std::vector<FrameFlags>& frames) {
  std::vector<MoveHistory::Step> steps;
  for (const FrameFlags& f : frames) steps.push_back(history.next(f.moved, f.quiet));
  return steps;
}

MonitorOptions counts(int confirm_frames, int quiet_frames) {
  MonitorOptions options;
  options.confirm_frames = confirm_frames;
  options.quiet_frames = quiet_frames;
  return options;
}

TEST(MoveHistory, AMoveIsConfirmedAfterConfirmFramesInARowAndSignalledOnce) {
  MoveHistory history(counts(3, 2));
  const auto steps = run(history, {{false, true}, {true, false}, {true, false}, {true, false}, {true, false}});
  EXPECT_EQ(steps[0].state, MonitorState::kStatic);
  EXPECT_EQ(steps[1].state, MonitorState::kSuspect);
  EXPECT_EQ(steps[2].state, MonitorState::kSuspect);
  EXPECT_EQ(steps[3].state, MonitorState::kMoved);
  EXPECT_TRUE(steps[3].event);
  EXPECT_EQ(steps[4].state, MonitorState::kMoved);
  for (std::size_t k : {0u, 1u, 2u, 4u}) EXPECT_FALSE(steps[k].event) << "frame " << k;
}

// One frame that agrees with the reference breaks the run: a person passing is not two moved frames in a row.
TEST(MoveHistory, AnUnmovedFrameBreaksTheRun) {
  MoveHistory history(counts(2, 2));
  const auto steps = run(history, {{true, false}, {false, false}, {true, false}, {true, false}});
  EXPECT_EQ(steps[1].state, MonitorState::kStatic);
  EXPECT_EQ(steps[2].state, MonitorState::kSuspect);
  EXPECT_TRUE(steps[3].event);
}

// After the move the scene settles once quiet_frames frames in a row agree with each other; a frame still
// swinging starts the count again.
TEST(MoveHistory, SettlesAfterQuietFramesInARow) {
  MoveHistory history(counts(1, 2));
  const auto steps =
      run(history, {{true, false}, {true, true}, {true, false}, {true, true}, {true, true}, {true, true}});
  EXPECT_TRUE(steps[0].event);
  EXPECT_EQ(steps[1].state, MonitorState::kMoved);
  EXPECT_EQ(steps[2].state, MonitorState::kMoved);
  EXPECT_EQ(steps[3].state, MonitorState::kMoved);
  EXPECT_EQ(steps[4].state, MonitorState::kSettled);
  EXPECT_EQ(steps[5].state, MonitorState::kSettled);
}

// The camera put back where the reference was: a quiet frame without motion ends the move, and a new move must be
// confirmed again.
TEST(MoveHistory, PutBackIsStaticAndANewMoveIsConfirmedAgain) {
  MoveHistory history(counts(2, 2));
  const auto steps = run(history, {{true, false}, {true, false}, {false, false}, {false, true}, {true, false},
                                   {true, false}});
  EXPECT_TRUE(steps[1].event);
  EXPECT_EQ(steps[2].state, MonitorState::kMoved);  // not moved, but not quiet yet: still swinging
  EXPECT_EQ(steps[3].state, MonitorState::kStatic);
  EXPECT_EQ(steps[4].state, MonitorState::kSuspect);
  EXPECT_TRUE(steps[5].event);
}

TEST(MoveHistory, ResetForgetsAConfirmedMove) {
  MoveHistory history(counts(2, 1));
  run(history, {{true, false}, {true, false}});
  history.reset();
  const MoveHistory::Step step = history.next(true, true);
  EXPECT_EQ(step.state, MonitorState::kSuspect);
  EXPECT_FALSE(step.event);
}

TEST(MoveHistory, CountsBelowOneCountAsOne) {
  MoveHistory history(counts(0, -3));
  EXPECT_EQ(history.next(false, true).state, MonitorState::kStatic);
  const MoveHistory::Step moved = history.next(true, true);
  EXPECT_TRUE(moved.event);
  EXPECT_EQ(history.next(true, true).state, MonitorState::kSettled);
}

}  // namespace
}  // namespace recal
