#pragma once
// The JSON form of pipeline results, as `recal recalibrate --json` and `recal monitor --json` print them.

#include <nlohmann/json.hpp>

#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/recalibrator.hpp"

namespace recal {

/// status (accepted|rejected), reason, explanation, mode, T_reference_current, T_world_camera,
/// translation_change_m, rotation_change_deg, confidence {...}, coarse {...}, fine {...}, timings_ms {...}.
nlohmann::json to_json(const RecalibrationResult& result);
/// frame, state, moved, event, translation_m, rotation_deg, z_score, agreement, samples, time_ms.
nlohmann::json to_json(const MonitorObservation& observation);

}  // namespace recal
