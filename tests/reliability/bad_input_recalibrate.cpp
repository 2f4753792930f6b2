// recal recalibrate and recal monitor: missing and mismatched recordings, damaged calibrations and initial guesses,
// a bench-moved mode without a workspace, all-invalid depth. (A calibration it cannot write prints the result
// first and exits 3: tests/cli/cli_recalibrate_test.cpp.)
#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/image_io.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

/// The scenario's calibration.json of `recording` after `change`.
void change_calibration(const fs::path& recording, const std::function<void(Calibration&)>& change) {
  Calibration c = read_calibration(recording / "calibration.json");
  change(c);
  write_calibration(recording / "calibration.json", c);
}

/// `recal COMMAND --reference DIR/reference --current|--stream DIR/current ...` over the simulated static scenario
/// after `damage`; the message names `file` (relative to DIR, or an option such as "--out").
BadInputCase pipeline_row(std::string name, std::string command, std::function<void(const fs::path&)> damage,
                          std::string file, std::string problem, std::string extra = "") {
  return {std::move(name), [=](const fs::path& dir) {
            write_simulated_scenario(dir);
            damage(dir);
            const std::string current = command == "monitor" ? " --stream " : " --current ";
            std::string options = extra;  // %DIR% stands for `dir`
            for (std::size_t at; (at = options.find("%DIR%")) != std::string::npos;) {
              options.replace(at, 5, dir.string());
            }
            return CliCall{command + " --reference " + quoted(dir / "reference") + current + quoted(dir / "current") +
                               options,
                           file.rfind("--", 0) == 0 ? file : (dir / file).string(), problem};
          }};
}

void nothing(const fs::path&) {}

}  // namespace

std::vector<BadInputCase> recalibrate_bad_inputs() {
  return {
      pipeline_row("recalibrate_reference_missing", "recalibrate",
                   [](const fs::path& dir) { fs::remove_all(dir / "reference"); }, "reference", "does not exist"),
      pipeline_row("recalibrate_current_missing", "recalibrate",
                   [](const fs::path& dir) { fs::remove_all(dir / "current"); }, "current", "does not exist"),
      pipeline_row("recalibrate_current_not_a_recording", "recalibrate",
                   [](const fs::path& dir) { fs::remove(dir / "current" / "calibration.json"); }, "current",
                   "not a recording"),
      pipeline_row("recalibrate_mismatched_intrinsics", "recalibrate",
                   [](const fs::path& dir) {
                     change_calibration(dir / "current", [](Calibration& c) { c.camera.fx += 2; });
                   },
                   "current/calibration.json", "differs from the reference's"),
      pipeline_row("recalibrate_mismatched_depth_scale", "recalibrate",
                   [](const fs::path& dir) {
                     change_calibration(dir / "current", [](Calibration& c) { c.depth_scale_m = 0.0001; });
                   },
                   "current/calibration.json", "depth_scale_m differs"),
      pipeline_row("recalibrate_calibration_of_another_camera", "recalibrate",
                   [](const fs::path& dir) { write_file(dir / "other.json", calibration_text()); },
                   "reference", "differs from the reference's",
                   " --calibration %DIR%/other.json"),
      pipeline_row("recalibrate_nan_in_calibration", "recalibrate",
                   [](const fs::path& dir) {
                     const fs::path file = dir / "reference" / "calibration.json";
                     write_file(file, replaced(read_file(file), "\"fx\": ", "\"fx\": NaN, \"_\": "));
                   },
                   "reference/calibration.json", "not valid JSON"),
      pipeline_row("recalibrate_bench_moved_without_workspace", "recalibrate",
                   [](const fs::path& dir) {
                     for (const char* which : {"reference", "current"}) {
                       change_calibration(dir / which, [](Calibration& c) { c.workspace_world.reset(); });
                     }
                   },
                   "reference/calibration.json", "needs the workspace box of the bench",
                   " --mode bench-moved --no-keypoints"),
      // A box typed in another frame (10 m away): the bench-moved registration would have nothing to work with.
      pipeline_row("recalibrate_bench_moved_workspace_off_the_bench", "recalibrate",
                   [](const fs::path& dir) {
                     change_calibration(dir / "reference", [](Calibration& c) {
                       c.workspace_world->min.x() += 10;
                       c.workspace_world->max.x() += 10;
                     });
                   },
                   "reference/calibration.json", "workspace_world holds 0.0% of the valid depth points",
                   " --mode bench-moved --no-keypoints"),
      pipeline_row("recalibrate_frame_missing", "recalibrate", nothing, "current",
                   "no frame 7 (--frame); its frames are 0", " --frame 7"),
      // Not "the default frame": a negative index is a mistake, and the message says which frames there are.
      pipeline_row("recalibrate_negative_frame", "recalibrate", nothing, "current",
                   "no frame -1 (--frame); its frames are 0", " --frame -1"),
      pipeline_row("recalibrate_init_non_rigid", "recalibrate",
                   [](const fs::path& dir) {
                     write_file(dir / "init.json",
                                R"({"T_reference_current": [[1,0,0,0],[0,1,0,0],[0,0,3,0],[0,0,0,1]]})");
                   },
                   "init.json", "rigid", " --init %DIR%/init.json"),
      {"recalibrate_all_invalid_depth",
       [](const fs::path& dir) {
         write_simulated_scenario(dir);
         const fs::path depth = dir / "current" / "depth" / "000000.png";
         const DepthImage old = read_png16(depth);
         write_png16(depth, DepthImage(old.width, old.height, 0));
         CliCall call{"recalibrate --json --no-keypoints --reference " + quoted(dir / "reference") + " --current " +
                          quoted(dir / "current") + " --out " + quoted(dir / "calibration.json"),
                      (dir / "current").string(), "\"reason\": \"too_few_points\"", 1};
         call.result_on_stdout = true;
         return call;
       }},
  };
}

std::vector<BadInputCase> monitor_bad_inputs() {
  return {
      pipeline_row("monitor_stream_missing", "monitor", [](const fs::path& dir) { fs::remove_all(dir / "current"); },
                   "current", "does not exist"),
      pipeline_row("monitor_mismatched_intrinsics", "monitor",
                   [](const fs::path& dir) {
                     change_calibration(dir / "current", [](Calibration& c) { c.camera.cy -= 1; });
                   },
                   "current/calibration.json", "differs from the reference's"),
      pipeline_row("monitor_reference_without_frames", "monitor",
                   [](const fs::path& dir) {
                     fs::remove_all(dir / "reference" / "depth");
                     fs::create_directories(dir / "reference" / "depth");
                   },
                   "reference", "no frames"),
      pipeline_row("monitor_out_without_recalibrate", "monitor", nothing, "--out", "needs --recalibrate",
                   " --out %DIR%/calibration.json"),
      pipeline_row("monitor_gravity_not_three_numbers", "monitor", nothing, "--gravity", "three finite numbers",
                   " --gravity 0,nan,1"),
  };
}

}  // namespace recal::testing
