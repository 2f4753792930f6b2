#include "kernel_scale.hpp"

#include <algorithm>
#include <cmath>

namespace recal::detail {

void scale_sample(const Correspondences& pairs, std::vector<std::uint32_t>& elements) {
  elements.clear();
  const std::size_t n = pairs.size();
  const std::size_t run = std::max<std::size_t>(1, n / kScaleSamples);
  for (std::size_t first = 0, k = 0; first < n; first += run, ++k) {
    const std::size_t i = first + (run > 1 ? (k * 2654435761u >> 7) % run : 0);  // Knuth's multiplicative hash
    if (i < n && pairs.matched(i)) elements.push_back(static_cast<std::uint32_t>(i));
  }
}

double kernel_scale(const KernelScale& scale, std::vector<double>& sample_sizes) {
  if (!scale.adaptive) return scale.value;
  double median = 0;
  if (!sample_sizes.empty()) {
    for (double& size : sample_sizes) size = std::abs(size);
    const auto middle = sample_sizes.begin() + static_cast<std::ptrdiff_t>(sample_sizes.size() / 2);
    std::nth_element(sample_sizes.begin(), middle, sample_sizes.end());
    median = *middle;
  }
  return std::max(scale.mad_factor * 1.4826 * median, scale.min_value);
}

}  // namespace recal::detail
