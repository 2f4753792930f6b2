#pragma once
// The projective association inner loop (internal): project and round, then read the target pixel and gate by
// distance, in two passes over each chunk of points (projective_kernel.cpp says why); eight points per step,
// vectorised across points, no branch. The window search (radius > 0) stays in the plain loop of
// projective_associator.cpp.

#include <cstddef>
#include <cstdint>

#include "recal/core/intrinsics.hpp"

namespace recal::detail {

struct ProjectiveKernelInput {
  const float* sx;  ///< centred source positions
  const float* sy;
  const float* sz;
  const float* target_points;  ///< target pixels in the camera frame, rows x y z 0 (NaN: no point)
  float Rc[9], tc[3];          ///< centred source -> target camera (row-major R)
  float fx, fy, cx, cy;
  bool distorted;                          ///< apply the Brown-Conrady model below
  DistortionF distortion;
  int width, height;                       ///< target grid [px]
  float max_distance_sq;                   ///< [m^2]
};

/// Writes target[i] (pixel index or kNoMatch) and distance_sq[i] for i in [begin, end).
void projective_block(const ProjectiveKernelInput& in, std::size_t begin, std::size_t end, std::uint32_t* target,
                      float* distance_sq);

}  // namespace recal::detail
