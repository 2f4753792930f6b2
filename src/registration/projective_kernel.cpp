#include "projective_kernel.hpp"

#include <cstring>

#include "recal/registration/correspondences.hpp"
#include "simd_clones.hpp"
#include "simd_rows.hpp"

namespace recal::detail {

namespace {

constexpr int kLanes = 8;


// Eight source points: positions in sx/sy/sz, results to target/distance_sq (all eight lanes written).
inline __attribute__((always_inline)) void group(const ProjectiveKernelInput& in, const float* sx, const float* sy,
                                                 const float* sz, std::uint32_t* target, float* distance_sq) {
  Float8 x, y, z;
  std::memcpy(&x, sx, sizeof x);
  std::memcpy(&y, sy, sizeof y);
  std::memcpy(&z, sz, sizeof z);
  // Into the target camera and onto its image plane.
  const Float8 cx = in.Rc[0] * x + in.Rc[1] * y + in.Rc[2] * z + in.tc[0];
  const Float8 cy = in.Rc[3] * x + in.Rc[4] * y + in.Rc[5] * z + in.tc[1];
  const Float8 cz = in.Rc[6] * x + in.Rc[7] * y + in.Rc[8] * z + in.tc[2];
  const Int8 in_front = cz > 0.0f;
  const Float8 safe_z = in_front ? cz : Float8{} + 1.0f;
  Float8 nx = cx / safe_z, ny = cy / safe_z;
  if (in.distorted) distort_in_place(in.distortion, in.distortion.rational, nx, ny);
  const Float8 u = in.fx * nx + in.cx, v = in.fy * ny + in.cy;
  // Pixel (0, 0) covers [-0.5, 0.5)^2; inside the image u + 0.5 > 0, so truncation rounds correctly.
  const Int8 inside = in_front & (u > -0.5f) & (v > -0.5f) & (u < static_cast<float>(in.width) - 0.5f) &
                      (v < static_cast<float>(in.height) - 0.5f);
  const Int8 ui = __builtin_convertvector(inside ? u + 0.5f : Float8{}, Int8);
  const Int8 vi = __builtin_convertvector(inside ? v + 0.5f : Float8{}, Int8);
  const Int8 pixel = vi * in.width + ui;
  std::uint32_t j[kLanes];  // 0 for lanes outside the image (their result is dropped)
  std::memcpy(j, &pixel, sizeof j);
  // The eight target pixels as columns x, y, z.
  Float8 q[4];
  gather_rows(in.target_points, j, q);
  const Float8 qx = q[0], qy = q[1], qz = q[2];
  // Distance in the camera frame (the same as in any other).
  const Float8 dx = cx - qx, dy = cy - qy, dz = cz - qz;
  const Float8 d2 = dx * dx + dy * dy + dz * dz;
  const Int8 ok = inside & (d2 <= in.max_distance_sq);  // NaN (empty pixel) fails
  const Int8 result = ok ? pixel : Int8{} + static_cast<std::int32_t>(kNoMatch);
  const Float8 distance = ok ? d2 : Float8{};
  std::memcpy(target, &result, sizeof result);
  std::memcpy(distance_sq, &distance, sizeof distance);
}

}  // namespace

RECAL_SIMD_CLONES
void projective_block(const ProjectiveKernelInput& in, std::size_t begin, std::size_t end, std::uint32_t* target,
                      float* distance_sq) {
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) group(in, in.sx + i, in.sy + i, in.sz + i, target + i, distance_sq + i);
  if (i == end) return;
  // Tail: the real points padded with copies of the centroid; only the real lanes' results are kept.
  float sx[kLanes] = {}, sy[kLanes] = {}, sz[kLanes] = {}, d[kLanes];
  std::uint32_t t[kLanes];
  for (std::size_t l = 0; i + l < end; ++l) {
    sx[l] = in.sx[i + l];
    sy[l] = in.sy[i + l];
    sz[l] = in.sz[i + l];
  }
  group(in, sx, sy, sz, t, d);
  for (std::size_t l = 0; i + l < end; ++l) {
    target[i + l] = t[l];
    distance_sq[i + l] = d[l];
  }
}

}  // namespace recal::detail
