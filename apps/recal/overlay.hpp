#pragma once
// Before/after pictures of a recalibration, as the source study drew them: the reference cloud and the current
// cloud in the world frame, seen from above and from the side, in two colours. Where the calibration is right the
// two coincide (the overlap is drawn white).

#include <filesystem>
#include <string>

#include "recal/core/box.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal::cli {

enum class OverlayView { kTop, kSide };

/// Writes a PNG of `reference_world` (orange) and `current_world` (cyan), world frame [m], orthographic over
/// `region` (top: x right, y up; side: x right, z up), with `title` drawn at the top.
void write_overlay(const std::filesystem::path& file, const PointCloud& reference_world,
                   const PointCloud& current_world, const AlignedBox& region, OverlayView view,
                   const std::string& title);

}  // namespace recal::cli
