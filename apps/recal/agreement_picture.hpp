#pragma once
// Where the current frame agrees with the reference at the pose a recalibration found: the picture to look at
// after a `disagreement`. The reference image, each pixel the verdict's depth comparison reached coloured green
// where the posed current frame lands on the same surface within the noise, red where it lands a little off (a
// near miss: what a wrong pose leaves everywhere, and a moved object, a hand or a person leaves where they are);
// the rest in grey by its reference depth (not compared: outside the current view, occluded, or too far off to
// say). The verdict's line is written on top.

#include <filesystem>

#include "recal/core/frame.hpp"
#include "recal/pipeline/recalibrator.hpp"

namespace recal::cli {

/// Writes the picture of `result` (from `recalibrator` on `current`) as an RGB PNG of the reference camera's size.
void write_agreement_picture(const std::filesystem::path& file, const Recalibrator& recalibrator,
                             const Frame& current, const RecalibrationResult& result);

}  // namespace recal::cli
