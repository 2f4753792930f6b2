#include "point_to_plane_kernel.hpp"

#include <cstring>

#include "recal/registration/engine/correspondences.hpp"
#include "simd_clones.hpp"
#include "simd_rows.hpp"

namespace recal::detail {

namespace {

// Eight points at a time in GCC/Clang vector types: the compiler maps them onto whatever the clone's ISA has
// (2 x SSE, AVX2, AVX-512), with no branch in the loop. The target side is read as one 16-byte tangent-plane row
// per point (nx ny nz d) and transposed in registers, far cheaper than four separate gathers. A
// short tail is padded with unmatched lanes, so every point goes through the same arithmetic, and the lanes are
// added in a fixed order at the end: the result does not depend on the thread count.
constexpr int kLanes = 8;


struct Accumulator {
  Double8 sum[28];             // normal_equations.hpp layout up to the cost
  std::uint64_t pairs = 0;     // pairs with positive weight (= scalar residuals)
};

// How the pairs are weighted: all 1, by given per-element weights, or by a robust kernel of the residual just
// formed (IRLS; the weights are stored for the model's update as well).
enum class Weighting { kUnit, kGiven, kKernel };

// Up to eight source elements copied into padded lanes: the lanes past `count` are unmatched, at the origin, so a
// short tail goes through the same arithmetic as a full group.
struct Lanes {
  float sx[kLanes] = {}, sy[kLanes] = {}, sz[kLanes] = {};
  std::uint32_t pair[kLanes];
};

template <class ElementOf>
inline __attribute__((always_inline)) void load_lanes(const PointToPlaneKernelInput& in, std::size_t count,
                                                      ElementOf element_of, Lanes& lanes) {
  for (std::size_t l = 0; l < kLanes; ++l) {
    lanes.pair[l] = kNoMatch;
    if (l >= count) continue;
    const std::size_t i = element_of(l);
    lanes.pair[l] = in.pair[i];
    lanes.sx[l] = in.sx[i];
    lanes.sy[l] = in.sy[i];
    lanes.sz[l] = in.sz[i];
  }
}

// One group of eight lanes. pair[l] == kNoMatch (or weight <= 0) marks a lane that contributes nothing.
// `given` (kGiven) holds the lanes' weights; `kernel_weights` (kKernel) receives them.
template <Weighting kWeighting, KernelKind kKernel>
inline __attribute__((always_inline)) void group(const PointToPlaneKernelInput& in, const float* sx,
                                                 const float* sy, const float* sz, const std::uint32_t* pair,
                                                 const double* given, double* kernel_weights, Accumulator& acc) {
  // A lane without a pair reads the zero row after the last plane (n = 0, d = 0): its residual and Jacobian come
  // out as exact zeros, so no lane needs masking. Weights multiply, so a zero weight removes a pair as well.
  const std::uint32_t zero_row = in.zero_row;
  std::uint32_t j[kLanes];
  bool matched[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    matched[l] = pair[l] != kNoMatch;
    j[l] = matched[l] ? pair[l] : zero_row;
  }
  // The eight target planes as columns nx, ny, nz, d.
  Float8 plane[4];
  gather_rows(in.target_planes, j, plane);
  const Float8 mx = plane[0], my = plane[1], mz = plane[2], md = plane[3];

  Float8 vx, vy, vz;
  std::memcpy(&vx, sx, sizeof vx);
  std::memcpy(&vy, sy, sizeof vy);
  std::memcpy(&vz, sz, sizeof vz);
  const Float8 px = in.R[0] * vx + in.R[1] * vy + in.R[2] * vz + in.t[0];
  const Float8 py = in.R[3] * vx + in.R[4] * vy + in.R[5] * vz + in.t[1];
  const Float8 pz = in.R[6] * vx + in.R[7] * vy + in.R[8] * vz + in.t[2];
  // Chen & Medioni 1991: r = (p - q) . n = n . p - d, J = [(p x n)^T, n^T].
  const Float8 rf = px * mx + py * my + pz * mz - md;
  const Float8 c0 = py * mz - pz * my, c1 = pz * mx - px * mz, c2 = px * my - py * mx;
  const Float8 c3 = mx, c4 = my, c5 = mz;
  const Double8 r = __builtin_convertvector(rf, Double8);
  const Double8 J[6] = {__builtin_convertvector(c0, Double8), __builtin_convertvector(c1, Double8),
                        __builtin_convertvector(c2, Double8), __builtin_convertvector(c3, Double8),
                        __builtin_convertvector(c4, Double8), __builtin_convertvector(c5, Double8)};
  Double8 w = Double8{} + 1.0;
  if constexpr (kWeighting == Weighting::kGiven) {
    std::memcpy(&w, given, sizeof w);
    w = w > 0.0 ? w : Double8{};
  }
  if constexpr (kWeighting == Weighting::kKernel) {
    w = kernel_weight<kKernel>((r < 0.0 ? -r : r) * in.inverse_kernel_scale);
    std::memcpy(kernel_weights, &w, sizeof w);
  }
  for (int l = 0; l < kLanes; ++l) {
    acc.pairs += static_cast<unsigned>(matched[l]) & static_cast<unsigned>(kWeighting == Weighting::kUnit || w[l] > 0);
  }
  Double8* s = acc.sum;
  // Unweighted, w = 1: the multiplications can go.
  constexpr bool kWeighted = kWeighting != Weighting::kUnit;
  const Double8 w0 = kWeighted ? w * J[0] : J[0], w1 = kWeighted ? w * J[1] : J[1];
  const Double8 w2 = kWeighted ? w * J[2] : J[2], w3 = kWeighted ? w * J[3] : J[3];
  const Double8 w4 = kWeighted ? w * J[4] : J[4], w5 = kWeighted ? w * J[5] : J[5];
  s[0] += w0 * J[0], s[1] += w0 * J[1], s[2] += w0 * J[2], s[3] += w0 * J[3], s[4] += w0 * J[4];
  s[5] += w0 * J[5];
  s[6] += w1 * J[1], s[7] += w1 * J[2], s[8] += w1 * J[3], s[9] += w1 * J[4], s[10] += w1 * J[5];
  s[11] += w2 * J[2], s[12] += w2 * J[3], s[13] += w2 * J[4], s[14] += w2 * J[5];
  s[15] += w3 * J[3], s[16] += w3 * J[4], s[17] += w3 * J[5];
  s[18] += w4 * J[4], s[19] += w4 * J[5];
  s[20] += w5 * J[5];
  s[21] += w0 * r, s[22] += w1 * r, s[23] += w2 * r, s[24] += w3 * r, s[25] += w4 * r, s[26] += w5 * r;
  s[27] += (kWeighted ? w * r : r) * r;  // halved at the end
}

template <Weighting kWeighting, KernelKind kKernel = KernelKind::kNone>
inline __attribute__((always_inline)) void block(const PointToPlaneKernelInput& in, std::size_t begin,
                                                  std::size_t end, double* sums) {
  constexpr bool kGiven = kWeighting == Weighting::kGiven, kKernelWeights = kWeighting == Weighting::kKernel;
  Accumulator acc;
  for (Double8& a : acc.sum) a = Double8{};
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) {
    group<kWeighting, kKernel>(in, in.sx + i, in.sy + i, in.sz + i, in.pair + i, kGiven ? in.weights + i : nullptr,
                               kKernelWeights ? in.kernel_weights + i : nullptr, acc);
  }
  if (i < end) {
    Lanes lanes;
    load_lanes(in, end - i, [i](std::size_t l) { return i + l; }, lanes);
    double given[kLanes] = {}, kernel_weights[kLanes];
    for (std::size_t l = 0; kGiven && i + l < end; ++l) given[l] = in.weights[i + l];
    group<kWeighting, kKernel>(in, lanes.sx, lanes.sy, lanes.sz, lanes.pair, given, kernel_weights, acc);
    for (std::size_t l = 0; kKernelWeights && i + l < end; ++l) in.kernel_weights[i + l] = kernel_weights[l];
  }
  for (int k = 0; k < 28; ++k) {
    double total = 0;
    for (int l = 0; l < kLanes; ++l) total += acc.sum[k][l];
    sums[k] += k == 27 ? 0.5 * total : total;
  }
  sums[28] += static_cast<double>(acc.pairs);  // one scalar residual per pair
  sums[29] += static_cast<double>(acc.pairs);
}

// |n . p - d| for eight lanes (zero for lanes without a pair, which read the zero row).
inline __attribute__((always_inline)) void sizes_group(const PointToPlaneKernelInput& in, const float* sx,
                                                       const float* sy, const float* sz, const std::uint32_t* pair,
                                                       double* sizes) {
  std::uint32_t j[kLanes];
  for (int l = 0; l < kLanes; ++l) j[l] = pair[l] != kNoMatch ? pair[l] : in.zero_row;
  Float8 plane[4];
  gather_rows(in.target_planes, j, plane);
  Float8 vx, vy, vz;
  std::memcpy(&vx, sx, sizeof vx);
  std::memcpy(&vy, sy, sizeof vy);
  std::memcpy(&vz, sz, sizeof vz);
  const Float8 px = in.R[0] * vx + in.R[1] * vy + in.R[2] * vz + in.t[0];
  const Float8 py = in.R[3] * vx + in.R[4] * vy + in.R[5] * vz + in.t[1];
  const Float8 pz = in.R[6] * vx + in.R[7] * vy + in.R[8] * vz + in.t[2];
  const Float8 r = px * plane[0] + py * plane[1] + pz * plane[2] - plane[3];
  const Double8 size = __builtin_convertvector(r < 0.0f ? -r : r, Double8);
  std::memcpy(sizes, &size, sizeof size);
}

}  // namespace

RECAL_SIMD_CLONES
void point_to_plane_sizes(const PointToPlaneKernelInput& in, std::size_t begin, std::size_t end, double* sizes) {
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) sizes_group(in, in.sx + i, in.sy + i, in.sz + i, in.pair + i, sizes + i);
  if (i == end) return;
  Lanes lanes;
  load_lanes(in, end - i, [i](std::size_t l) { return i + l; }, lanes);
  double out[kLanes];
  sizes_group(in, lanes.sx, lanes.sy, lanes.sz, lanes.pair, out);
  for (std::size_t l = 0; i + l < end; ++l) sizes[i + l] = out[l];
}

RECAL_SIMD_CLONES
void point_to_plane_sizes_at(const PointToPlaneKernelInput& in, const std::uint32_t* elements, std::size_t n,
                             double* sizes) {
  for (std::size_t k = 0; k < n; k += kLanes) {
    Lanes lanes;
    load_lanes(in, n - k, [&](std::size_t l) { return elements[k + l]; }, lanes);
    double out[kLanes];
    sizes_group(in, lanes.sx, lanes.sy, lanes.sz, lanes.pair, out);
    for (std::size_t l = 0; l < kLanes && k + l < n; ++l) sizes[k + l] = out[l];
  }
}

RECAL_SIMD_CLONES
void point_to_plane_block(const PointToPlaneKernelInput& in, std::size_t begin, std::size_t end, double* sums) {
  switch (in.kernel) {
    case KernelKind::kHuber: return block<Weighting::kKernel, KernelKind::kHuber>(in, begin, end, sums);
    case KernelKind::kCauchy: return block<Weighting::kKernel, KernelKind::kCauchy>(in, begin, end, sums);
    case KernelKind::kTukey: return block<Weighting::kKernel, KernelKind::kTukey>(in, begin, end, sums);
    case KernelKind::kGemanMcClure: return block<Weighting::kKernel, KernelKind::kGemanMcClure>(in, begin, end, sums);
    case KernelKind::kNone:
    case KernelKind::kOther: break;
  }
  if (in.weights != nullptr) {
    block<Weighting::kGiven>(in, begin, end, sums);
  } else {
    block<Weighting::kUnit>(in, begin, end, sums);
  }
}

}  // namespace recal::detail
