// recal features and recal match: missing and damaged recordings, frames that do not exist, all-invalid depth,
// detector specs that do not parse, a drawing it cannot write.
#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "recal/io/image_io.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

/// The simulated static scenario with every depth pixel of the current frame invalid.
void blank_current_depth(const fs::path& dir) {
  const fs::path depth = dir / "current" / "depth" / "000000.png";
  const DepthImage old = read_png16(depth);
  write_png16(depth, DepthImage(old.width, old.height, 0));
}

}  // namespace

std::vector<BadInputCase> features_bad_inputs() {
  return {
      {"features_recording_missing",
       [](const fs::path& dir) {
         return CliCall{"features --recording " + quoted(dir / "absent"), (dir / "absent").string(), "does not exist"};
       }},
      {"features_frame_missing",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         return CliCall{"features --frame 9 --recording " + quoted(recording), recording.string(),
                        "no frame 9 (--frame); its frames are 0-1"};
       }},
      {"features_truncated_ir",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         const fs::path ir = recording / "ir" / "000000.png";
         write_file(ir, cut(read_file(ir), -30));
         return CliCall{"features --recording " + quoted(recording), ir.string(), "PNG"};
       }},
      {"features_unknown_detector",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         return CliCall{"features --detector orbb --recording " + quoted(recording), "feature config", "orbb"};
       }},
      {"features_unwritable_drawing",
       [](const fs::path& dir) {
         write_simulated_scenario(dir);
         write_file(dir / "blocker", "a file\n");
         return CliCall{"features --recording " + quoted(dir / "reference") + " --draw " +
                            quoted(dir / "blocker" / "keypoints.png"),
                        (dir / "blocker").string(), "", 1};
       }},
  };
}

std::vector<BadInputCase> match_bad_inputs() {
  return {
      {"match_current_missing",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         return CliCall{"match --reference " + quoted(recording) + " --current " + quoted(dir / "absent"),
                        (dir / "absent").string(), "does not exist"};
       }},
      {"match_reference_frame_missing",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         return CliCall{"match --reference-frame 5 --reference " + quoted(recording) + " --current " +
                            quoted(recording),
                        recording.string(), "no frame 5"};
       }},
      {"match_unknown_source",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         return CliCall{"match --source tracks --reference " + quoted(recording) + " --current " + quoted(recording),
                        "unknown correspondence source", "tracks"};
       }},
      {"match_current_all_invalid_depth",
       [](const fs::path& dir) {
         write_simulated_scenario(dir);
         blank_current_depth(dir);
         CliCall call{"match --json --reference " + quoted(dir / "reference") + " --current " + quoted(dir / "current"),
                      (dir / "current").string(), "\"status\": \"too_few_keypoints\"", 1};
         call.result_on_stdout = true;
         return call;
       }},
  };
}

}  // namespace recal::testing
