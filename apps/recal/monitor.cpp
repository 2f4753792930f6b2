// recal monitor: watches a stream of frames for a bump of the camera or the bench and, on request, recalibrates
// on the first quiet frame after a confirmed move.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "pipeline_options.hpp"
#include "recal/core/error.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/calibration_lineage.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/pipeline/result_json.hpp"

namespace recal::cli {
namespace {

struct MonitorCliOptions {
  PipelineOptions pipeline;
  std::string stream;
  bool recalibrate = false;
  std::string out;
  bool json = false;
  bool follow = false;
  int poll_ms = 100;
  double idle_timeout_s = 10;
  bool quiet = false;
};

std::string describe(const MonitorObservation& o) {
  std::ostringstream s;
  s << std::fixed << "frame " << o.frame_index << ": " << to_string(o.state);
  if (o.event) s << "  << MOVE CONFIRMED";
  s << std::setprecision(2) << "  (" << 1e3 * o.translation_m << " mm, " << std::setprecision(3) << o.rotation_deg
    << " deg, z " << std::setprecision(1) << o.z_score << ", agreement " << 100 * o.counts.agreement() << "%, "
    << std::setprecision(2) << o.time_ms << " ms)";
  return s.str();
}

int run_monitor(const MonitorCliOptions& o) {
  if (!o.out.empty() && !o.recalibrate) throw Error("monitor: --out needs --recalibrate", ErrorKind::kUsage);
  PreparedReference reference = prepare_reference(o.pipeline);
  const RecalibrationOptions recalibration = recalibration_options(o.pipeline, reference.model->calibration());
  RecordingReader stream(o.stream);
  check_same_camera(reference.model->calibration(), stream.calibration(), (stream.directory() / "calibration.json").string());

  // The model the monitor compares with; replaced by the recalibrated frame after an accepted recalibration.
  std::unique_ptr<ReferenceModel> model = std::move(reference.model);
  const Calibration anchored = model->calibration();  // anchored at the reference recording's capture pose
  auto monitor = std::make_unique<BumpMonitor>(*model);
  std::size_t next = 0, frames = 0, events = 0, recalibrations = 0, rejected = 0;
  auto last_new_frame = std::chrono::steady_clock::now();
  for (;;) {
    const std::vector<int>& indices = stream.frame_indices();
    for (; next < indices.size(); ++next) {
      const Frame frame = stream.read_frame(indices[next]);
      const MonitorObservation observation = monitor->observe(frame);
      ++frames;
      events += observation.event;
      if (o.json) {
        std::cout << to_json(observation).dump() << '\n';
      } else if (!o.quiet || observation.state != MonitorState::kStatic) {
        std::cout << describe(observation) << '\n';
      }
      if (!(o.recalibrate && observation.state == MonitorState::kSettled)) continue;

      const Recalibrator recalibrator(*model, recalibration);
      const RecalibrationResult result = recalibrator.recalibrate(frame);
      ++recalibrations;
      if (o.json) {
        nlohmann::json j = to_json(result);
        j["frame"] = frame.index;
        std::cout << nlohmann::json{{"recalibration", j}}.dump() << '\n';
      } else {
        std::cout << "frame " << frame.index << ": recalibration " << (result.accepted ? "ACCEPTED" : "REJECTED")
                  << " (" << to_string(result.reason) << "): " << result.explanation << '\n';
      }
      if (!result.accepted) {
        ++rejected;
        monitor->reset();
        continue;
      }
      // The written calibration keeps the reference recording's anchor, so that it stays the one to compose from
      // in a later run against that recording.
      const Calibration updated =
          updated_calibration(anchored, result.T_world_camera, recalibration_record(o.pipeline, o.stream, frame));
      if (!o.out.empty()) CalibrationStore(o.out).commit(updated);
      // Watch for the next bump against the scene as it is now: this frame becomes the monitor's reference,
      // anchored at the pose just found.
      Calibration scene_now = updated;
      scene_now.reference = ReferenceAnchor{updated.T_world_camera, frame_checksum(frame)};
      ReferenceOptions options;
      options.num_threads = o.pipeline.threads;
      options.prepare_keypoints = !o.pipeline.no_keypoints;
      model = std::make_unique<ReferenceModel>(scene_now, std::vector<Frame>{frame}, options);
      monitor = std::make_unique<BumpMonitor>(*model);
    }
    std::cout.flush();
    if (!o.follow) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(o.poll_ms));
    if (stream.refresh() > 0) {
      last_new_frame = std::chrono::steady_clock::now();
    } else if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_new_frame).count() >
               o.idle_timeout_s) {
      break;
    }
  }
  if (!o.json) {
    std::cout << frames << " frames, " << events << " move(s) confirmed, " << recalibrations << " recalibration(s)"
              << (rejected ? ", " + std::to_string(rejected) + " rejected" : std::string()) << '\n';
  }
  return rejected > 0 ? kExitRejected : kExitSuccess;
}

}  // namespace

Command add_monitor_command(CLI::App& parent) {
  auto options = std::make_shared<MonitorCliOptions>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "monitor",
      "Watch a recording (which may grow while it runs, with --follow) for a bump of the camera or the bench:\n"
      "per frame static / suspect / moved / settled / occluded; with --recalibrate, recalibrate on the first quiet\n"
      "frame after a confirmed move.");
  add_pipeline_options(*app, options->pipeline);
  app->add_option("--stream", options->stream, "Recording to watch")->required();
  app->add_flag("--recalibrate", options->recalibrate, "Recalibrate once a confirmed move has settled");
  app->add_option("--out", options->out, "Calibration file to update after an accepted recalibration");
  app->add_flag("--json", options->json, "One JSON object per line");
  app->add_flag("--follow", options->follow, "Keep reading new frames as they are written");
  app->add_option("--poll-ms", options->poll_ms, "With --follow: how often to look for new frames [ms]")
      ->check(CLI::Range(1, 60000));
  app->add_option("--idle-timeout", options->idle_timeout_s, "With --follow: stop after this long without a frame [s]")
      ->check(CLI::PositiveNumber);
  app->add_flag("--changes-only", options->quiet, "Print only frames that are not static");
  command.app = app;
  command.run = [options] { return run_monitor(*options); };
  return command;
}

}  // namespace recal::cli
