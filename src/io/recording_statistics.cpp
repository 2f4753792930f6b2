#include "recal/io/recording_statistics.hpp"

#include <algorithm>
#include <vector>

namespace recal {

DepthStatistics depth_statistics(const RecordingReader& recording, std::optional<std::size_t> max_frames) {
  DepthStatistics s;
  const Calibration& calibration = recording.calibration();
  // Which raw codes are measurements, decided once for all 65536 codes.
  std::vector<std::uint8_t> valid_code(65536);
  for (std::size_t code = 0; code < valid_code.size(); ++code) {
    valid_code[code] = calibration.is_valid_depth(static_cast<std::uint16_t>(code)) ? 1 : 0;
  }
  // A histogram of raw codes gives the exact median over any number of frames in fixed memory.
  std::vector<std::uint64_t> histogram(65536, 0);
  const std::vector<int>& indices = recording.frame_indices();
  const std::size_t n = std::min(indices.size(), max_frames.value_or(indices.size()));
  double ratio_sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Frame frame = recording.read_frame(indices[k]);
    std::size_t valid = 0;
    for (std::uint16_t d : frame.depth.pixels) {
      if (valid_code[d]) {
        ++valid;
        ++histogram[d];
      }
    }
    const double ratio = frame.depth.pixels.empty() ? 0.0 : static_cast<double>(valid) / static_cast<double>(frame.depth.size());
    ratio_sum += ratio;
    s.valid_ratio_min = k == 0 ? ratio : std::min(s.valid_ratio_min, ratio);
    s.valid_ratio_max = k == 0 ? ratio : std::max(s.valid_ratio_max, ratio);
    s.valid_pixels += valid;
    s.frames_with_ir += frame.ir.has_value();
    s.frames_with_color += frame.color.has_value();
  }
  s.frames_examined = n;
  s.valid_ratio_mean = n ? ratio_sum / static_cast<double>(n) : 0.0;
  if (s.valid_pixels > 0) {
    std::size_t lowest = 0, highest = 65535;
    while (histogram[lowest] == 0) ++lowest;
    while (histogram[highest] == 0) --highest;
    std::uint64_t below = 0;
    std::size_t median = lowest;
    for (; median <= highest; ++median) {
      below += histogram[median];
      if (2 * below >= s.valid_pixels) break;
    }
    s.depth_min_m = static_cast<double>(lowest) * calibration.depth_scale_m;
    s.depth_max_m = static_cast<double>(highest) * calibration.depth_scale_m;
    s.depth_median_m = static_cast<double>(median) * calibration.depth_scale_m;
  }
  return s;
}

}  // namespace recal
