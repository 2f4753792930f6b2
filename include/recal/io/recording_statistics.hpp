#pragma once
// Pixel statistics of a recording's depth frames, for `recal info` and for checking an import.

#include <cstddef>
#include <optional>

#include "recal/io/recording.hpp"

namespace recal {

struct DepthStatistics {
  std::size_t frames_examined = 0;
  double valid_ratio_mean = 0;  ///< fraction of pixels with a measurement (Calibration::is_valid_depth)
  double valid_ratio_min = 0;
  double valid_ratio_max = 0;
  std::size_t valid_pixels = 0;  ///< over all examined frames
  double depth_min_m = 0;        ///< over every valid pixel of the examined frames [m]; 0 when none is valid
  double depth_max_m = 0;
  double depth_median_m = 0;
  std::size_t frames_with_ir = 0;
  std::size_t frames_with_color = 0;
};

/// Reads the first `max_frames` frames (all by default) and summarises their depth. Throws recal::Error for a bad
/// frame, like RecordingReader::read_frame. Single-threaded; reads frames one at a time (memory of one frame).
DepthStatistics depth_statistics(const RecordingReader& recording, std::optional<std::size_t> max_frames = std::nullopt);

}  // namespace recal
