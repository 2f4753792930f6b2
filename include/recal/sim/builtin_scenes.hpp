#pragma once
// The built-in work cells, written in the scene JSON schema (so `recal simulate --print-scene` gives a template):
//   empty-table      a bare workbench, two people at it, floor, a back wall and a cabinet (the study's phase 2)
//   filled-bench     a workbench with a pegboard of tools, storage bins, a shelf, labelled boxes, a round container,
//                    a tray of parts, tools and papers (the study's phase 3)
//   cluttered-bench  filled-bench plus a seeded scatter of small items
// Seed 0 is the canonical layout; other seeds jitter positions, orientations and texture layouts (and, for
// cluttered-bench, which items are scattered where), reproducibly.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recal/sim/scene.hpp"

namespace recal::sim {

std::vector<std::string> builtin_scene_names();
bool is_builtin_scene(const std::string& name);

/// The scene description of a built-in cell. Throws recal::Error (kBadInput) for an unknown name.
nlohmann::json builtin_scene_json(const std::string& name, std::uint64_t seed = 0);
Scene builtin_scene(const std::string& name, std::uint64_t seed = 0);

/// A built-in name, or else the path of a scene JSON file (the seed then only matters for built-ins).
Scene load_scene(const std::string& name_or_file, std::uint64_t seed = 0);

}  // namespace recal::sim
