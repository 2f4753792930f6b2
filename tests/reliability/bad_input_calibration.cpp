// recal calibration set: poses and workspaces that are slips (millimetres for metres, a box in another frame, a
// rotation typed with few decimals, a reflection), a damaged or misspelt calibration.json, targets that do not
// exist. Every row leaves the recording as it was.
#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

/// `recal calibration set DIR/reference FLAGS` on the simulated static scenario after `damage`; the message names
/// `file` (relative to DIR, or a flag such as "--matrix").
BadInputCase set_row(std::string name, std::string flags, std::string file, std::string problem,
                     std::function<void(const fs::path&)> damage = [](const fs::path&) {}) {
  return {std::move(name), [=](const fs::path& dir) {
            write_simulated_scenario(dir);
            damage(dir);
            return CliCall{"calibration set " + quoted(dir / "reference") + " " + flags,
                           file.rfind("--", 0) == 0 ? file : (dir / file).string(), problem};
          }};
}

}  // namespace

std::vector<BadInputCase> calibration_bad_inputs() {
  const std::string calibration = "reference/calibration.json";
  return {
      set_row("calibration_set_millimetres", "--translation 0,-200,1400", calibration,
              "puts the camera 1414.214 m from the world origin, beyond the sensor's range (10 m): did you "
              "type millimetres?"),
      set_row("calibration_set_workspace_off_the_bench", "--workspace-min 9.2,-0.4,0 --workspace-max 10.8,0.4,0.5",
              calibration, "workspace_world holds 0.0% of the valid depth points"),
      // The pose moves the first frame's points 5 m aside, out of the workspace.
      set_row("calibration_set_pose_that_misses_the_workspace", "--translation 5,-0.2,1.4", calibration,
              "workspace_world holds 0.0% of the valid depth points"),
      set_row("calibration_set_rotation_typed_with_four_decimals",
              "--matrix '1 0 0 0; 0 -0.9778 0.2095 -0.2; 0 -0.2095 -0.9778 1.4; 0 0 0 1'", "--matrix",
              "add --orthonormalise to use the nearest rotation"),
      set_row("calibration_set_reflection", "--matrix '-1 0 0 0; 0 1 0 0; 0 0 1 1; 0 0 0 1' --orthonormalise",
              "--matrix", "is a reflection or singular"),
      set_row("calibration_set_not_a_rotation", "--matrix '1 0.3 0 0; 0 1 0 0; 0 0 1 1; 0 0 0 1' --orthonormalise",
              "--matrix", "too far from any rotation"),
      set_row("calibration_set_matrix_of_fifteen_numbers", "--matrix 1,0,0,0,0,1,0,0,0,0,1,0,0,0,0", "--matrix",
              "must be 16 finite numbers"),
      set_row("calibration_set_last_row", "--matrix 1,0,0,0,0,1,0,0,0,0,1,1,0,0,1,1", "--matrix",
              "the last row must be 0 0 0 1"),
      set_row("calibration_set_quaternion_not_unit", "--quaternion -0.9893,0,0,0.1047", "--quaternion",
              "has norm 0.9948249, not 1"),
      set_row("calibration_set_translation_nan", "--translation 0,nan,1", "--translation",
              "must be three finite numbers x,y,z [m]"),
      set_row("calibration_set_workspace_inverted", "--workspace-min 1,0,0 --workspace-max 0,1,1", "--workspace-min",
              "must not exceed --workspace-max"),
      set_row("calibration_set_pixel_outside_the_image", "--workspace-around-pixel 600,10",
              "--workspace-around-pixel", "lies outside the 512x424 image"),
      set_row("calibration_set_misspelt_field_in_the_file", "--translation 0,-0.2,1.4", calibration,
              "unknown field worksapce_world (did you mean workspace_world?)",
              [](const fs::path& dir) {
                const fs::path file = dir / "reference" / "calibration.json";
                write_file(file, replaced(read_file(file), "\"workspace_world\"", "\"worksapce_world\""));
              }),
      {"calibration_set_target_missing",
       [](const fs::path& dir) {
         return CliCall{"calibration set " + quoted(dir / "absent") + " --translation 0,0,1",
                        (dir / "absent").string(), "does not exist"};
       }},
  };
}

}  // namespace recal::testing
