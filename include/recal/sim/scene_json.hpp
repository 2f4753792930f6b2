#pragma once
// Scene description files (format "recal-scene/1", schema in docs/SIMULATOR.md): users describe their own work
// cell, the built-in cells are written in the same schema.
//
// Parsing validates every field and rejects unknown ones; errors are recal::Error (kind kBadInput) naming the file
// and the field: "[recal] cell.json: objects[2].size must be an array of 3 numbers in (0, 10] [m]".

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "recal/sim/scene.hpp"
#include "recal/sim/sensor_model.hpp"

namespace recal::sim {

/// Builds a scene from its JSON description; `context` (the file name) prefixes error messages.
Scene scene_from_json(const nlohmann::json& json, const std::string& context);
/// Reads and parses a scene file.
Scene read_scene(const std::filesystem::path& file);

/// Applies a JSON object of SensorModel fields ({"lateral_noise_px": 0.3, "multipath": true, ...}) to `model`.
/// `context` names the file and section in errors.
void apply_sensor_overrides(const nlohmann::json& sensor, const std::string& context, SensorModel& model);

}  // namespace recal::sim
