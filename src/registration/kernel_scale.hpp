#pragma once
// The adaptive kernel scale of one iteration (internal): c = mad_factor x 1.4826 x median |r| over a sample of the
// matched pairs, at least min_value (robust_kernel.hpp, KernelScale).
//
// The median is taken over one pair drawn from each of kScaleSamples equal runs of pairs (the matched ones
// counted): a scale needs two digits, not an exact median of 200k values (1024 samples give it to about 4 %), and
// a model then needs residual sizes for the sample only. The draw inside a run is a fixed hash of the run's number,
// so the sample is deterministic and cannot alias with a periodic pattern of the cloud (every third point an
// outlier, one image row in N).

#include <cstdint>
#include <vector>

#include "recal/registration/engine/correspondences.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal::detail {

inline constexpr std::size_t kScaleSamples = 1024;

/// The matched source elements whose residual sizes set the adaptive scale, in increasing order.
void scale_sample(const Correspondences& pairs, std::vector<std::uint32_t>& elements);

/// c from the residual sizes of the sample (reordered in place); the fixed value when `scale` is not adaptive.
/// 1.4826 x median |r| is the standard deviation of zero-mean Gaussian residuals, estimated robustly.
double kernel_scale(const KernelScale& scale, std::vector<double>& sample_sizes);

/// c for the current pairs: the fixed value, or the adaptive one from the sampled pairs' residual sizes, which
/// sizes_at(elements, n, sizes) gives the model's way. `sample` and `sample_sizes` are scratch.
template <class SizesAt>
double kernel_scale(const KernelScale& scale, const Correspondences& pairs, std::vector<std::uint32_t>& sample,
                    std::vector<double>& sample_sizes, SizesAt&& sizes_at) {
  sample_sizes.clear();
  if (scale.adaptive) {
    scale_sample(pairs, sample);
    sample_sizes.resize(sample.size());
    sizes_at(sample.data(), sample.size(), sample_sizes.data());
  }
  return kernel_scale(scale, sample_sizes);
}

}  // namespace recal::detail
