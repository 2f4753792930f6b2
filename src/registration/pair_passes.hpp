#pragma once
// The two passes every residual model makes over the current pairs (internal to the registration area), so that a
// model writes only its per-pair arithmetic.

#include <vector>

#include "block_reduction.hpp"
#include "normal_equations.hpp"
#include "recal/registration/engine/correspondences.hpp"

namespace recal::detail {

/// H, b, cost over the matched pairs with positive weight: fn(i, j, w, sums) adds pair (i, j) into `sums`
/// (normal_equations.hpp layout). Deterministic for any thread count.
template <class Fn>
void accumulate_pairs(const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                      std::vector<double>& partials, LinearSystem& system, Fn&& fn) {
  double total[kSystemWidth];
  reduce_blocks(pairs.size(), num_threads, kSystemWidth, partials, total,
                [&](std::size_t begin, std::size_t end, double* sums) {
                  for (std::size_t i = begin; i < end; ++i) {
                    if (!pairs.matched(i)) continue;
                    const double w = weights.empty() ? 1.0 : weights[i];
                    if (w > 0) fn(i, pairs.target[i], w, sums);
                  }
                });
  to_linear_system(total, system);
}

/// sizes[i] = fn(i, j) for matched pairs, 0 for the rest.
template <class Fn>
void pair_sizes(const Correspondences& pairs, int num_threads, std::vector<double>& sizes, Fn&& fn) {
  sizes.resize(pairs.size());
  for_each_block(pairs.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) sizes[i] = pairs.matched(i) ? fn(i, pairs.target[i]) : 0.0;
  });
}

}  // namespace recal::detail
