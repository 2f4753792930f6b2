#pragma once
// Correspondences of one iteration: for every source element, the target element it is paired with (or none).
//
// Dense per source element, so that associators, rejectors and residual models all walk the same arrays in the
// same order and the result never depends on how work was split between threads. What a "target element" is
// belongs to the associator that made the pairs: a target point for kd-tree and projective association, a voxel
// Gaussian for NDT.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace recal {

/// Marks a source element without a partner.
inline constexpr std::uint32_t kNoMatch = 0xFFFFFFFFu;

struct Correspondences {
  std::vector<std::uint32_t> target;  ///< per source element: target element index or kNoMatch
  std::vector<float> distance_sq;     ///< per source element: squared distance to that element [m^2]

  std::size_t size() const { return target.size(); }
  /// Resizes for `n` source elements without releasing memory; entries are left to the associator.
  void resize(std::size_t n) {
    target.resize(n);
    distance_sq.resize(n);
  }
  bool matched(std::size_t i) const { return target[i] != kNoMatch; }
  void reject(std::size_t i) { target[i] = kNoMatch; }
  std::size_t count_matched() const;
};

}  // namespace recal
