// Watches a stream for a bump and recalibrates once the scene has settled.
//
//   monitor REFERENCE_DIR STREAM_DIR     the stream's frames in time order (`recal simulate --sequence`)
// Prints one line per state change; exit code 0 when a bump was found and the recalibration accepted.
#include <cstdio>

#include "recal/core/error.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_recording.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: monitor REFERENCE_DIR STREAM_DIR\n");
    return 2;
  }
  try {
    const recal::RecordingReader reference(argv[1]);
    const auto model = recal::load_reference_model(reference, std::nullopt, recal::ReferenceOptions{});
    const recal::RecordingReader stream(argv[2], model->calibration());
    recal::BumpMonitor monitor(model);  // one per stream: observe() keeps the move history
    const recal::Recalibrator recalibrator(model);

    recal::MonitorState last = recal::MonitorState::kStatic;
    for (const int index : stream.frame_indices()) {
      const recal::Frame frame = stream.read_frame(index);
      const recal::MonitorObservation seen = monitor.observe(frame);
      if (seen.state != last) {
        std::printf("frame %d: %s (motion z-score %.0f, %zu of %zu tiles disagree)\n", index,
                    recal::to_string(seen.state).c_str(), seen.z_score, seen.disagreeing_tiles, seen.judged_tiles);
        last = seen.state;
      }
      if (seen.state == recal::MonitorState::kSettled) {
        const recal::RecalibrationResult result = recalibrator.recalibrate(frame);
        std::printf("recalibrated on frame %d: %s\n", index, result.explanation.c_str());
        return result.accepted ? 0 : 1;
      }
    }
    std::printf("no settled bump in %zu frames\n", stream.frame_count());
    return 1;
  } catch (const recal::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
