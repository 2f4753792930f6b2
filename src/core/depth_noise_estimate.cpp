#include "recal/core/depth_noise_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace recal {

double measured_noise_scale(const DepthImage& depth, const Calibration& calibration, int row_stride) {
  const DepthNoiseModel& model = calibration.depth_noise;
  const double scale = calibration.depth_scale_m;
  const int step = std::max(1, row_stride);
  const double inverse_sqrt6 = 1 / std::sqrt(6.0);
  std::vector<float> ratios;
  ratios.reserve(static_cast<std::size_t>(depth.width / 2) * static_cast<std::size_t>(depth.height / step + 1));
  for (int v = 0; v < depth.height; v += step) {
    const std::uint16_t* row =
        depth.pixels.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(depth.width);
    for (int u = 1; u + 1 < depth.width; u += 2) {
      const std::uint16_t left = row[u - 1], centre = row[u], right = row[u + 1];
      if (!calibration.is_valid_depth(centre) || !calibration.is_valid_depth(left) ||
          !calibration.is_valid_depth(right)) {
        continue;
      }
      const double z = centre * scale;
      const double sigma = model.sigma_m(z);
      const double to_left = (static_cast<double>(left) - centre) * scale;
      const double to_right = (static_cast<double>(right) - centre) * scale;
      if (std::abs(to_left) > 20 * sigma || std::abs(to_right) > 20 * sigma) continue;  // an edge
      ratios.push_back(static_cast<float>(std::abs(to_left + to_right) * inverse_sqrt6 / sigma));
    }
  }
  if (ratios.size() < 500) return 0.0;
  // The median places a cut that leaves out the edges; the mean of what is inside it gives the scale (with depth
  // in whole millimetres the ratios are discrete, and a median of a discrete variable is off by up to a step,
  // 8 % at 1 m, while the mean is not).
  const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), middle, ratios.end());
  const double cut = 4 * std::max(0.25, *middle / 0.6745);  // 4 sigmas of |N(0, k^2)|
  double sum = 0;
  std::size_t n = 0;
  for (float r : ratios) {
    if (r > cut) continue;
    sum += r;
    ++n;
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n) / std::sqrt(2 / M_PI);  // E|x| = sqrt(2 / pi) k
}

}  // namespace recal
