// recal simulate: damaged scene JSON files and an output it cannot write.
#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

// A one-box cell, valid; the rows damage one thing in it.
const char* const kScene = R"({"objects": [{"type": "box", "position": [0, 0, 0], "size": [0.1, 0.2, 0.1]}]})";

/// `recal simulate --scene FILE --scenario static --out DIR` where FILE holds `text`.
BadInputCase simulate_scene(std::string name, std::function<std::string()> text, std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path file = dir / "cell.json";
            write_file(file, text());
            return CliCall{"simulate --scene " + quoted(file) + " --scenario static --out " + quoted(dir / "out"),
                           file.string(), problem};
          }};
}

}  // namespace

std::vector<BadInputCase> simulate_bad_inputs() {
  const std::string scene = kScene;
  return {
      {"simulate_scene_missing",
       [](const fs::path& dir) {
         return CliCall{"simulate --scene " + quoted(dir / "absent.json") + " --scenario static --out " +
                            quoted(dir / "out"),
                        (dir / "absent.json").string(), "is neither a built-in scene"};
       }},
      simulate_scene("simulate_scene_not_json", [] { return std::string("objects: box\n"); }, "is not valid JSON"),
      simulate_scene("simulate_scene_truncated", [=] { return cut(scene, -10); }, "is not valid JSON"),
      simulate_scene("simulate_scene_nan_literal", [=] { return replaced(scene, "0.2", "NaN"); },
                     "is not valid JSON"),
      simulate_scene("simulate_scene_number_overflow", [=] { return replaced(scene, "0.2", "1e400"); },
                     "number overflow"),
      simulate_scene("simulate_scene_string_for_number", [=] { return replaced(scene, "0.2", "\"wide\""); },
                     "objects[0].size must be an array of 3 numbers"),
      simulate_scene("simulate_scene_negative_size", [=] { return replaced(scene, "0.2", "-0.2"); },
                     "objects[0].size"),
      simulate_scene("simulate_scene_unknown_field", [=] { return replaced(scene, "\"size\"", "\"sise\""); },
                     "objects[0].sise is not a known field"),
      simulate_scene("simulate_scene_not_an_object", [] { return std::string("[1, 2, 3]"); }, "must be a JSON object"),
      {"simulate_unwritable_output",
       [](const fs::path& dir) {
         write_file(dir / "blocker", "a file\n");
         return CliCall{"simulate --scene empty-table --scenario static --out " + quoted(dir / "blocker" / "out"),
                        (dir / "blocker").string(), "", 1};
       }},
  };
}

}  // namespace recal::testing
