// Scene description files (recal-scene/1, the simulator's work cells): any bytes in a scene JSON file.
#include "fuzz_target.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scene_json.hpp"

namespace {

using namespace recal;

void write_seeds(const std::filesystem::path& dir) {
  // The built-in cells are written in the schema users write their own cells in.
  for (const std::string& name : sim::builtin_scene_names()) {
    fuzz::write_seed(dir, name + ".json", sim::builtin_scene_json(name).dump(1));
  }
  fuzz::write_seed(dir, "cluttered_seed_7.json", sim::builtin_scene_json("cluttered-bench", 7).dump());
}

void fuzz_one(std::string_view input) {
  const auto file = fuzz::write_scratch_file("cell.json", input);
  const sim::Scene scene = sim::read_scene(file);
  for (const sim::SceneObject& object : scene.objects) {
    fuzz::check(object.T_parent_object.matrix().allFinite(), "an accepted scene places an object at a non-finite pose");
  }
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
