#pragma once
// `monitor`: the bump monitor's two promises, measured on simulated streams (the main job's targets: no false alarm
// over 10,000 frames with people moving; a 2 mm / 0.1 degree bump confirmed within 3 frames; <= 0.5 ms per frame).
//
// False alarms: streams of the `people` scenario (camera and bench still, people walking and reaching over the bench,
// a seed per stream), each frame observed by a BumpMonitor on the still reference; every confirmed event is a
// false alarm, every `moved` frame a suspicion. Full: 100 streams x 100 frames; quick: 2 x 10.
// Detection: camera bumps of 2 mm and 0.1 degree along each axis, and larger ones up to 20 cm / 10 degrees, with
// people in view, seeds per bump; the frame at which the move is confirmed (1-based; 0 when not within the stream's
// 5 frames; 3 in quick). Full: 8 seeds per bump; quick: 1.
//
// Outputs (in <out>/monitor/): monitor_frames.csv (one row per observed frame), monitor_bumps.csv (one row per bump
// stream), monitor.png (the motion z-score of still frames against bumped ones, and the time per frame),
// summary.md.

#include <filesystem>

#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// The experiment (see the file comment); registered as "monitor".
ExperimentOutput run_monitor_soak(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
