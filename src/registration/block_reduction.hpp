#pragma once
// Deterministic parallel passes over source elements (internal to the registration area).
//
// Work is cut into fixed blocks of kBlockSize elements whatever the thread count; each block's sums are computed by
// one thread and stored, then the block sums are added in block order. The floating-point operations and their
// order are therefore the same for 1, 2 or 16 threads, and so is every bit of the result.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace recal::detail {

inline constexpr std::size_t kBlockSize = 2048;

inline std::size_t block_count(std::size_t n) { return (n + kBlockSize - 1) / kBlockSize; }

/// Calls fn(begin, end) for every block, spread over `num_threads`.
template <class Fn>
void for_each_block(std::size_t n, int num_threads, Fn&& fn) {
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>(block_count(n));
#pragma omp parallel for num_threads(num_threads) schedule(dynamic, 1) if (num_threads > 1 && blocks > 1)
  for (std::ptrdiff_t k = 0; k < blocks; ++k) {
    const std::size_t begin = static_cast<std::size_t>(k) * kBlockSize;
    fn(begin, std::min(n, begin + kBlockSize));
  }
}

/// Sums of `width` doubles per block: fn(begin, end, double* sums) adds into sums (zeroed first); returns the
/// block sums added in block order in `total` (width entries). `partials` is scratch, reused between calls.
template <class Fn>
void reduce_blocks(std::size_t n, int num_threads, std::size_t width, std::vector<double>& partials, double* total,
                   Fn&& fn) {
  const std::size_t blocks = block_count(n);
  if (partials.size() < blocks * width) partials.resize(blocks * width);
  for_each_block(n, num_threads, [&](std::size_t begin, std::size_t end) {
    double* sums = partials.data() + (begin / kBlockSize) * width;
    std::fill(sums, sums + width, 0.0);
    fn(begin, end, sums);
  });
  std::fill(total, total + width, 0.0);
  for (std::size_t k = 0; k < blocks; ++k) {
    const double* sums = partials.data() + k * width;
    for (std::size_t c = 0; c < width; ++c) total[c] += sums[c];
  }
}

}  // namespace recal::detail
