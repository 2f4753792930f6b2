#include "projective_kernel.hpp"

#include <algorithm>
#include <cstring>

#include "recal/registration/engine/correspondences.hpp"
#include "simd_clones.hpp"
#include "simd_rows.hpp"

namespace recal::detail {

namespace {

constexpr int kLanes = 8;

// The points go through in chunks of kChunk, each in two passes over a small buffer that stays in L1 (5 KiB).
// In one pass, a group's dependency chain (transform, divide, distort, round, read the pixel, compare) is about 110
// cycles long from its source load to its store, and the reorder window holds only about three groups of ~130
// instructions: the core waits on the chain, not on its units (39 cycles per group measured on Zen 5, against ~25
// for the instructions alone). Split at the pixel index, each pass has a short chain and many groups in flight, and
// the second pass loads the indices it needs as scalars instead of extracting them from a vector register. The
// arithmetic is unchanged, and so is every result.
constexpr std::size_t kChunk = 256;

struct Projected {
  float x[kChunk], y[kChunk], z[kChunk];  // the point in the target camera frame [m]
  std::uint32_t pixel[kChunk];            // its pixel index, 0 outside the image (that read is dropped)
  std::int32_t inside[kChunk];            // all bits set when it lies in front of the camera and inside the image
};

// Pass 1 on eight source points (positions in sx/sy/sz): into the target camera, onto its image plane, to a pixel.
inline __attribute__((always_inline)) void project(const ProjectiveKernelInput& in, const float* sx, const float* sy,
                                                   const float* sz, Projected& p, std::size_t k) {
  Float8 x, y, z;
  std::memcpy(&x, sx, sizeof x);
  std::memcpy(&y, sy, sizeof y);
  std::memcpy(&z, sz, sizeof z);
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
  std::memcpy(p.x + k, &cx, sizeof cx);
  std::memcpy(p.y + k, &cy, sizeof cy);
  std::memcpy(p.z + k, &cz, sizeof cz);
  std::memcpy(p.pixel + k, &pixel, sizeof pixel);
  std::memcpy(p.inside + k, &inside, sizeof inside);
}

// Pass 2 on eight projected points: read their target pixels, gate by distance, write target/distance_sq (all eight).
inline __attribute__((always_inline)) void gate(const ProjectiveKernelInput& in, const Projected& p, std::size_t k,
                                                std::uint32_t* target, float* distance_sq) {
  // The eight target pixels as columns x, y, z.
  Float8 q[4];
  gather_rows(in.target_points, p.pixel + k, q);
  Float8 cx, cy, cz;
  Int8 inside;
  std::memcpy(&cx, p.x + k, sizeof cx);
  std::memcpy(&cy, p.y + k, sizeof cy);
  std::memcpy(&cz, p.z + k, sizeof cz);
  std::memcpy(&inside, p.inside + k, sizeof inside);
  // Distance in the camera frame (the same as in any other).
  const Float8 dx = cx - q[0], dy = cy - q[1], dz = cz - q[2];
  const Float8 d2 = dx * dx + dy * dy + dz * dz;
  const Int8 ok = inside & (d2 <= in.max_distance_sq);  // NaN (empty pixel) fails
  Int8 pixel;
  std::memcpy(&pixel, p.pixel + k, sizeof pixel);
  const Int8 result = ok ? pixel : Int8{} + static_cast<std::int32_t>(kNoMatch);
  const Float8 distance = ok ? d2 : Float8{};
  std::memcpy(target, &result, sizeof result);
  std::memcpy(distance_sq, &distance, sizeof distance);
}

}  // namespace

RECAL_SIMD_CLONES
void projective_block(const ProjectiveKernelInput& in, std::size_t begin, std::size_t end, std::uint32_t* target,
                      float* distance_sq) {
  Projected p;
  for (std::size_t c = begin; c < end; c += kChunk) {
    const std::size_t n = std::min(kChunk, end - c), full = n / kLanes * kLanes;
    for (std::size_t k = 0; k < full; k += kLanes) project(in, in.sx + c + k, in.sy + c + k, in.sz + c + k, p, k);
    if (full < n) {
      // Tail: the real points padded with copies of the centroid; only the real lanes' results are kept.
      float sx[kLanes] = {}, sy[kLanes] = {}, sz[kLanes] = {};
      for (std::size_t l = 0; full + l < n; ++l) {
        sx[l] = in.sx[c + full + l];
        sy[l] = in.sy[c + full + l];
        sz[l] = in.sz[c + full + l];
      }
      project(in, sx, sy, sz, p, full);
    }
    for (std::size_t k = 0; k < full; k += kLanes) gate(in, p, k, target + c + k, distance_sq + c + k);
    if (full < n) {
      float d[kLanes];
      std::uint32_t t[kLanes];
      gate(in, p, full, t, d);
      for (std::size_t l = 0; full + l < n; ++l) {
        target[c + full + l] = t[l];
        distance_sq[c + full + l] = d[l];
      }
    }
  }
}

}  // namespace recal::detail
