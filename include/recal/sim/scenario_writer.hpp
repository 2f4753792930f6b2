#pragma once
// Writes simulated recordings in recording format v1 (docs/FORMATS.md) with their ground_truth.json and people
// masks (masks/NNNNNN.png, 255 = a person).

#include <filesystem>
#include <nlohmann/json.hpp>

#include "recal/sim/scenario.hpp"

namespace recal::sim {

/// One recording directory: calibration.json, depth/, ir/, masks/, ground_truth.json (with `scenario` as facts).
void write_recording(const SimulatedRecording& recording, const std::filesystem::path& directory,
                     const nlohmann::json& scenario);

/// `directory`/reference and `directory`/current, and `directory`/scenario.json (the settings and the true motion).
void write_scenario(const ScenarioResult& result, const std::filesystem::path& directory);

/// One recording: the reference frames, then the current frames (as_sequence); the scenario facts say at which
/// frame the change happens.
void write_sequence(const ScenarioResult& result, const std::filesystem::path& directory);

}  // namespace recal::sim
