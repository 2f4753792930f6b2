#pragma once
// The point-to-plane inner loop (internal): one branch-free pass over a block of source elements, vectorised across
// points. Positions, normals and Jacobians are formed in float from centred coordinates (errors ~1e-7 m); every
// product and sum of H and b is taken in double.

#include <cstddef>
#include <cstdint>

#include "robust_weights.hpp"

namespace recal::detail {

struct PointToPlaneKernelInput {
  const float* sx;  ///< centred source positions
  const float* sy;
  const float* sz;
  const std::uint32_t* pair;  ///< target element per source element, or kNoMatch
  const float* target_planes;  ///< per target element: nx ny nz d (centred), see RegistrationCloud::planes
  std::uint32_t zero_row;      ///< index of the all-zero row after the last element
  const double* weights;  ///< per source element, or nullptr for all 1 (ignored with a kernel)
  /// With a kernel (not kNone or kOther), each pair's weight is kernel(|r| / c), formed with the residual and stored
  /// in kernel_weights (one per source element) as well.
  KernelKind kernel;
  double inverse_kernel_scale;  ///< 1 / c
  double* kernel_weights;
  float R[9];  ///< row-major rotation of the centred estimate
  float t[3];
};

/// Adds the block [begin, end) into sums (normal_equations.hpp layout).
void point_to_plane_block(const PointToPlaneKernelInput& in, std::size_t begin, std::size_t end, double* sums);
/// sizes[i] = |r_i| for the block [begin, end) (0 without a pair); no weight is read or written.
void point_to_plane_sizes(const PointToPlaneKernelInput& in, std::size_t begin, std::size_t end, double* sizes);
/// sizes[k] = |r_i| of the elements i = elements[k], k < n (0 without a pair), by the same arithmetic.
void point_to_plane_sizes_at(const PointToPlaneKernelInput& in, const std::uint32_t* elements, std::size_t n,
                             double* sizes);

}  // namespace recal::detail
