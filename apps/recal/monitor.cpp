// recal monitor: watches a stream of frames for a bump of the camera or the bench and, on request, recalibrates
// on the first quiet frame after a confirmed move.
#include <algorithm>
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
#include "recal/pipeline/verdict_advice.hpp"
#include "verdict_output.hpp"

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
  int incomplete_polls = 5;
  bool quiet = false;
};

// The stream's own calibration.json when it has one (it must describe the reference's camera), else the
// reference's: a program that writes frames need not write a calibration.
RecordingReader open_stream(const std::string& directory, const Calibration& reference) {
  RecordingReader stream(directory, reference);
  if (stream.own_calibration()) {
    check_same_camera(reference, stream.calibration(), (stream.directory() / "calibration.json").string());
  }
  return stream;
}

void warn(const std::string& message) { std::cerr << "[recal] warning: " << message << std::endl; }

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
  RecordingReader stream = open_stream(o.stream, reference.model->calibration());
  const RecalibrationOptions recalibration = recalibration_options(o.pipeline, reference.model->calibration());
  const bool reference_has_ir = reference.recording->has_ir();
  if (reference.saved) {
    save_built_model(*reference.saved);  // the stream and the flags are good: keep the model for next time
    const ModelProvenance& provenance = reference.saved->provenance;
    if (o.json) {
      std::cout << nlohmann::json{{"reference_model", provenance_json(provenance)}}.dump() << '\n';
    } else {
      std::cout << "reference model " << provenance.describe() << '\n';
    }
  }

  // The model the monitor compares with; replaced by the recalibrated frame after an accepted recalibration.
  std::shared_ptr<const ReferenceModel> model = std::move(reference.model);
  const Calibration anchored = model->calibration();  // anchored at the reference recording's capture pose
  auto monitor = std::make_unique<BumpMonitor>(model);
  // With --recalibrate, the recalibrator for the model is made before the first frame, its searches ready: a bump
  // is answered without first preparing what the stages without keypoints need.
  std::unique_ptr<const Recalibrator> recalibrator;
  auto recalibrator_for = [&](const std::shared_ptr<const ReferenceModel>& m) {
    if (!o.recalibrate) return std::unique_ptr<const Recalibrator>();
    auto r = std::make_unique<const Recalibrator>(m, recalibration);
    r->prepare_searches();
    return r;
  };
  recalibrator = recalibrator_for(model);
  std::size_t frames = 0, events = 0, recalibrations = 0, rejected = 0, skipped = 0;
  // Frames are taken by index, in order, each once: a writer may add frames while one is waited for.
  std::optional<int> last_done;
  int waited_polls = 0;           // poll intervals the next frame has been waited for
  bool depth_only_stream = false; // no IR image appeared during a whole wait: the stream's frames come without
  auto last_new_frame = std::chrono::steady_clock::now();
  for (;;) {
    const std::vector<int>& indices = stream.frame_indices();
    auto next = last_done ? std::upper_bound(indices.begin(), indices.end(), *last_done) : indices.begin();
    for (; next != indices.end(); ++next) {
      if (o.follow) {
        // A writer may still be writing this frame: wait for it a few poll intervals, then go on without it.
        const bool expect_ir = stream.has_ir() || (reference_has_ir && !depth_only_stream);
        const FrameStatus status = stream.frame_status(*next, expect_ir);
        if (!status.complete && waited_polls < o.incomplete_polls) {
          ++waited_polls;
          break;
        }
        waited_polls = 0;
        if (!status.complete && status.missing_ir && !stream.has_ir()) {
          depth_only_stream = true;
          warn(o.stream + ": no IR image has appeared in ir/; reading the stream's frames without IR");
        } else if (!status.complete) {
          warn(status.reason + "; frame " + std::to_string(*next) + " skipped, still incomplete after " +
               std::to_string(o.incomplete_polls) + " poll intervals");
          if (o.json) std::cout << nlohmann::json{{"frame", *next}, {"skipped", status.reason}}.dump() << '\n';
          ++skipped;
          last_done = *next;
          continue;
        }
      }
      last_done = *next;
      const Frame frame = stream.read_frame(*next);
      const MonitorObservation observation = monitor->observe(frame);
      ++frames;
      events += observation.event;
      if (o.json) {
        std::cout << to_json(observation).dump() << '\n';
      } else if (!o.quiet || observation.state != MonitorState::kStatic) {
        std::cout << describe(observation) << '\n';
      }
      if (!(o.recalibrate && observation.state == MonitorState::kSettled)) continue;

      const RecalibrationResult result = recalibrator->recalibrate(frame);
      ++recalibrations;
      // The written calibration keeps the reference recording's anchor, so that it stays the one to compose from
      // in a later run against that recording. A write that fails is reported after the verdict and the pose: the
      // monitor stops then (exit 3), because the cell would go on with a calibration it believes is stored.
      std::optional<Calibration> updated;
      if (result.accepted) {
        updated = updated_calibration(anchored, result.T_world_camera,
                                      recalibration_record(o.pipeline, o.stream, frame));
      }
      std::string written, write_error;
      if (updated && !o.out.empty()) {
        try {
          CalibrationStore(o.out).commit(*updated);
          written = o.out;
        } catch (const Error& e) {
          write_error = e.what();
        }
      }
      if (o.json) {
        nlohmann::json j = result_json(result);
        j["frame"] = frame.index;
        if (!written.empty()) j["written"] = written;
        if (!write_error.empty()) j["write_error"] = write_error;
        std::cout << nlohmann::json{{"recalibration", j}}.dump() << '\n';
      } else {
        std::cout << "frame " << frame.index << ": recalibration " << verdict_line(result) << '\n';
        if (result.accepted) {
          std::cout << "  new T_world_camera:\n" << pose_lines(result.T_world_camera, "    ");
          if (!written.empty()) std::cout << "  written to " << written << '\n';
          if (!write_error.empty()) {
            std::cout << "  NOT WRITTEN to " << o.out << " (the error is on stderr); stopping\n";
          }
        } else {
          std::cout << "  next step: " << next_step(result.reason) << '\n';
        }
      }
      if (!write_error.empty()) {
        std::cout.flush();
        std::cerr << write_error << '\n';
        return kExitWriteFailed;
      }
      if (!result.accepted) {
        ++rejected;
        monitor->reset();
        continue;
      }
      // Watch for the next bump against the scene as it is now: this frame becomes the monitor's reference,
      // anchored at the pose just found.
      Calibration scene_now = *updated;
      scene_now.reference = ReferenceAnchor{updated->T_world_camera, frame_checksum(frame)};
      ReferenceOptions options;
      options.num_threads = o.pipeline.threads;
      options.prepare_keypoints = !o.pipeline.no_keypoints;
      model = std::make_shared<const ReferenceModel>(scene_now, std::vector<Frame>{frame}, options);
      monitor = std::make_unique<BumpMonitor>(model);
      recalibrator = recalibrator_for(model);
    }
    std::cout.flush();
    if (!o.follow) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(o.poll_ms));
    if (stream.refresh() > 0) {
      last_new_frame = std::chrono::steady_clock::now();
    } else if (waited_polls == 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                                  last_new_frame).count() > o.idle_timeout_s) {
      break;
    }
  }
  if (!o.json) {
    std::cout << frames << " frames, " << events << " move(s) confirmed, " << recalibrations << " recalibration(s)"
              << (rejected ? ", " + std::to_string(rejected) + " rejected" : std::string())
              << (skipped ? ", " + std::to_string(skipped) + " incomplete frame(s) skipped" : std::string()) << '\n';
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
      "frame after a confirmed move.\n"
      "Writing a stream that is followed: write each image under a temporary name that is not NNNNNN.png (e.g.\n"
      "NNNNNN.png.tmp) and rename it into place, the IR image before the depth image (recal lists frames by\n"
      "depth/). A frame caught half written or without its IR yet is waited for --incomplete-polls poll intervals,\n"
      "then skipped with a warning. The stream needs no calibration.json: without one, the reference's is used.\n"
      "Exit codes: 0 done, 1 a recalibration was rejected, 2 bad input or usage, 3 a recalibration was accepted\n"
      "but could not be written to --out (printed first; the monitor stops).");
  add_pipeline_options(*app, options->pipeline);
  app->add_option("--stream", options->stream,
                  "Recording to watch (its calibration.json, or the reference's when it has none)")
      ->required();
  app->add_flag("--recalibrate", options->recalibrate, "Recalibrate once a confirmed move has settled");
  app->add_option("--out", options->out, "Calibration file to update after an accepted recalibration");
  app->add_flag("--json", options->json, "One JSON object per line");
  app->add_flag("--follow", options->follow, "Keep reading new frames as they are written");
  app->add_option("--poll-ms", options->poll_ms, "With --follow: how often to look for new frames [ms]")
      ->check(CLI::Range(1, 60000));
  app->add_option("--idle-timeout", options->idle_timeout_s, "With --follow: stop after this long without a frame [s]")
      ->check(CLI::PositiveNumber);
  app->add_option("--incomplete-polls", options->incomplete_polls,
                  "With --follow: poll intervals to wait for a frame still being written (a PNG cut short, depth "
                  "without its IR) before skipping it with a warning")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app->add_flag("--changes-only", options->quiet, "Print only frames that are not static");
  command.app = app;
  command.run = [options] { return run_monitor(*options); };
  return command;
}

}  // namespace recal::cli
