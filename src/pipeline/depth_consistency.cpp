#include "recal/pipeline/depth_consistency.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "../registration/simd_clones.hpp"
#include "../registration/simd_rows.hpp"
#include "recal/core/error.hpp"

namespace recal {

double ConsistencyCounts::consistent_rmse_m() const {
  return consistent == 0 ? 0.0 : std::sqrt(sum_sq_residual_m2 / static_cast<double>(consistent));
}

DepthClassifier::DepthClassifier(const ConsistencyOptions& options, double fx)
    : a_mm_(static_cast<float>(options.noise.a_mm)),
      b_mm_per_m_(static_cast<float>(options.noise.b_mm_per_m)),
      c_mm_per_m2_(static_cast<float>(options.noise.c_mm_per_m2)),
      noise_factor_(static_cast<float>(options.noise_factor)),
      margin_m_(static_cast<float>(options.margin_m)),
      gross_factor_(static_cast<float>(options.gross_factor)),
      gross_min_m_(static_cast<float>(options.gross_min_m)),
      inverse_fx_(static_cast<float>(1.0 / fx)) {}

namespace {

// The points are compared a chunk at a time (a row of the organized cloud at the stride, or up to kChunk points),
// in four passes over small arrays, one per coordinate: (1) copy the current points out of the cloud, (2) eight
// at a time in GCC/Clang vector types, transform and project them with no branch, (3) one at a time, read their
// reference pixels, (4) eight at a time again, classify and count, then add the per-tile tallies. Keeping the
// per-lane reads and the vector arithmetic in separate passes lets each vector load find its data in the cache
// instead of waiting on eight narrow stores just made, and keeps the reads off the end of the projection's
// dependency chain (see read_reference). compare_chunk is compiled per ISA (simd_clones.hpp) with everything it
// calls inlined (flatten), so the eight lanes are one AVX register where the CPU has AVX2.
//
// Every operation is the one the per-point formulation does, in the same order, and the file is compiled without
// FMA contraction (src/pipeline/CMakeLists.txt): the counts and the sum of squared residuals come out bit for bit
// as from a plain loop over the points (DepthClassifier::classify), on every clone.
constexpr int kLanes = 8;
constexpr std::size_t kChunk = 512;
using detail::Float8;  // the registration kernels' vector types (simd_rows.hpp)
using detail::Int8;

template <class Lanes, class Scalar>
inline void load(const Scalar* lanes, Lanes& v) {
  static_assert(sizeof(Lanes) == kLanes * sizeof(Scalar));
  std::memcpy(&v, lanes, sizeof v);
}
template <class Lanes, class Scalar>
inline void store(const Lanes& v, Scalar* lanes) {
  static_assert(sizeof(Lanes) == kLanes * sizeof(Scalar));
  std::memcpy(lanes, &v, sizeof v);
}

// What one call compares, fixed for all its points.
struct Comparison {
  const PointCloud& current;
  const PointCloud& reference;
  float R[9], t[3];  // current -> reference camera, row-major R
  float fx, fy, cx, cy, u_max, v_max;  // reference camera; pixel (0, 0) covers [-0.5, 0.5)^2
  bool distorted;
  DistortionF distortion;
  int width;
  // A reference pixel takes part when (mask[j] != 0) != invert; without a mask the reference validity stands in
  // (non-zero wherever the pixel takes part at all).
  const std::uint8_t* mask;
  bool invert;
  DepthClassifier classifier;
  const std::uint32_t* tile_of_column;
  const std::uint32_t* tile_of_row;
};

// One chunk's points, kChunk lanes padded to a multiple of kLanes; lanes past the chunk's end are not usable.
struct Chunk {
  float x[kChunk], y[kChunk], z[kChunk];     // current frame [m], then reference camera frame
  float qx[kChunk], qy[kChunk], qz[kChunk];  // the reference point at the pixel [m]
  float nx[kChunk], ny[kChunk], nz[kChunk];  // and its normal
  std::int32_t usable[kChunk];   // -1: a measured, finite current point
  std::int32_t inside[kChunk];   // -1: usable, in front of the reference camera and inside its image
  std::int32_t taking_part[kChunk];  // -1: the pixel is valid and in the mask
  std::uint32_t column[kChunk], row[kChunk];  // the reference pixel (0, 0 when not inside)
  std::uint32_t tile[kChunk];
};

struct Tally {
  Int8 outside{}, consistent{}, near_miss{}, unrelated{};  // per lane; a true lane is -1, so subtracting counts
  double sum_sq_residual_m2 = 0;
  std::vector<std::uint32_t> tile_consistent, tile_near;
  std::vector<PosedSample>* samples = nullptr;  // ConsistencyOptions::samples
};

// Pass 2 for lanes [k, k + kLanes): into the reference camera and onto its pixel grid.
inline void project_group(const Comparison& c, Chunk& s, std::size_t k) {
  Float8 x, y, z;
  Int8 usable;
  load(s.x + k, x), load(s.y + k, y), load(s.z + k, z), load(s.usable + k, usable);
  // Not measured, or not finite: not compared and not counted (v - v is NaN for inf and NaN).
  usable &= (x - x == 0.0f) & (y - y == 0.0f) & (z - z == 0.0f);
  // In Eigen's order of the sums for R p + t: r0 x + (r1 y + r2 z), then + t.
  const Float8 px = c.R[0] * x + (c.R[1] * y + c.R[2] * z) + c.t[0];
  const Float8 py = c.R[3] * x + (c.R[4] * y + c.R[5] * z) + c.t[1];
  const Float8 pz = c.R[6] * x + (c.R[7] * y + c.R[8] * z) + c.t[2];
  const Int8 in_front = pz > 0.05f;
  const Float8 safe_z = in_front ? pz : Float8{} + 1.0f;
  Float8 mx = px / safe_z, my = py / safe_z;
  if (c.distorted) distort_in_place(c.distortion, c.distortion.rational, mx, my);
  const Float8 pu = c.fx * mx + c.cx, pv = c.fy * my + c.cy;
  const Int8 inside = usable & in_front & (pu > -0.5f) & (pv > -0.5f) & (pu < c.u_max) & (pv < c.v_max);
  // Positive inside the image, so truncation rounds; lanes outside read pixel (0, 0) and are dropped.
  const Int8 u = __builtin_convertvector(inside ? pu + 0.5f : Float8{}, Int8);
  const Int8 v = __builtin_convertvector(inside ? pv + 0.5f : Float8{}, Int8);
  store(px, s.x + k), store(py, s.y + k), store(pz, s.z + k), store(usable, s.usable + k);
  store(inside, s.inside + k), store(u, s.column + k), store(v, s.row + k);
}

// Pass 3 for point k: its reference pixel's point, normal, mask and tile. A pass of its own so that the pixel comes
// from memory (a scalar load) rather than out of a vector register, and so that these loads do not wait at the end
// of the projection's long dependency chain: many points' reads are in flight at once.
inline void read_reference(const Comparison& c, Chunk& s, std::size_t k) {
  const std::size_t u = s.column[k], v = s.row[k], j = v * static_cast<std::size_t>(c.width) + u;
  const Eigen::Vector3f& q = c.reference.points[j];
  const Eigen::Vector3f& n = c.reference.normals[j];
  s.qx[k] = q.x(), s.qy[k] = q.y(), s.qz[k] = q.z();
  s.nx[k] = n.x(), s.ny[k] = n.y(), s.nz[k] = n.z();
  s.taking_part[k] = (c.reference.valid[j] != 0) & ((c.mask[j] != 0) != c.invert) ? -1 : 0;
  s.tile[k] = c.tile_of_row[v] + c.tile_of_column[u];
}

// Pass 4 for lanes [k, k + kLanes).
inline void classify_group(const Comparison& c, const Chunk& s, std::size_t k, Tally& tally) {
  Float8 px, py, pz, qx, qy, qz, nx, ny, nz;
  Int8 usable, compared, taking_part;
  load(s.x + k, px), load(s.y + k, py), load(s.z + k, pz), load(s.qx + k, qx), load(s.qy + k, qy);
  load(s.qz + k, qz), load(s.nx + k, nx), load(s.ny + k, ny), load(s.nz + k, nz);
  load(s.usable + k, usable), load(s.inside + k, compared), load(s.taking_part + k, taking_part);
  compared &= taking_part & (nx - nx == 0.0f) & (ny - ny == 0.0f) & (nz - nz == 0.0f);
  Float8 plane_distance;
  Int8 consistent, near_miss;
  c.classifier.classify_lanes(px - qx, py - qy, pz - qz, nx, ny, nz, qz, plane_distance, consistent, near_miss);
  consistent &= compared;
  near_miss &= compared;
  tally.outside -= usable & ~compared;
  tally.consistent -= consistent;
  tally.near_miss -= near_miss;
  tally.unrelated -= compared & ~(consistent | near_miss);
  if (tally.samples != nullptr) {
    for (int l = 0; l < kLanes; ++l) {
      if ((consistent[l] | near_miss[l]) == 0) continue;
      PosedSample sample;
      sample.pixel = s.row[k + l] * static_cast<std::uint32_t>(c.width) + s.column[k + l];
      sample.consistent = consistent[l] != 0;
      sample.point = Eigen::Vector3f(px[l], py[l], pz[l]);
      sample.reference_point = Eigen::Vector3f(qx[l], qy[l], qz[l]);
      tally.samples->push_back(sample);
    }
  }
  for (int l = 0; l < kLanes; ++l) {
    tally.tile_consistent[s.tile[k + l]] += static_cast<std::uint32_t>(consistent[l] & 1);
    tally.tile_near[s.tile[k + l]] += static_cast<std::uint32_t>(near_miss[l] & 1);
    // Adding 0 leaves the sum as it was: the same sum, in the same order, as over the consistent points alone.
    const double r = plane_distance[l];
    tally.sum_sq_residual_m2 += consistent[l] != 0 ? r * r : 0.0;
  }
}

// The current points first, first + step, ... (count <= kChunk of them).
RECAL_SIMD_CLONES __attribute__((flatten)) void compare_chunk(const Comparison& c, std::size_t first,
                                                              std::size_t step, std::size_t count, Chunk& s,
                                                              Tally& tally) {
  const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
  for (std::size_t k = 0; k < padded; ++k) {
    const bool real = k < count;
    const std::size_t i = real ? first + k * step : first;
    const Eigen::Vector3f& p = c.current.points[i];
    s.x[k] = p.x(), s.y[k] = p.y(), s.z[k] = p.z();
    s.usable[k] = real && c.current.is_valid(i) ? -1 : 0;
  }
  for (std::size_t k = 0; k < padded; k += kLanes) project_group(c, s, k);
  for (std::size_t k = 0; k < padded; ++k) read_reference(c, s, k);
  for (std::size_t k = 0; k < padded; k += kLanes) classify_group(c, s, k, tally);
}

std::size_t lanes_sum(const Int8& lanes) {
  std::size_t total = 0;
  for (int l = 0; l < kLanes; ++l) total += static_cast<std::uint32_t>(lanes[l]);
  return total;
}

}  // namespace

ConsistencyCounts compare_with_reference(const PointCloud& current, const Eigen::Isometry3d& T_reference_current,
                                         const PointCloud& reference, const Intrinsics& camera,
                                         const ConsistencyOptions& options) {
  if (!reference.organized() || reference.width != static_cast<std::size_t>(camera.width) ||
      reference.height != static_cast<std::size_t>(camera.height)) {
    throw Error("depth consistency: the reference cloud must be organized on the camera's pixel grid",
                ErrorKind::kUsage);
  }
  if (!reference.has_normals()) throw Error("depth consistency: the reference cloud needs normals", ErrorKind::kUsage);
  const std::size_t stride = static_cast<std::size_t>(std::max(1, options.stride));
  const int tile = std::max(1, options.tile_size_px);
  const int tiles_x = (camera.width + tile - 1) / tile, tiles_y = (camera.height + tile - 1) / tile;
  // The tile column of every image column and the first tile of every image row: no division per point.
  std::vector<std::uint32_t> tile_of_column, tile_of_row;
  for (int u = 0; u < camera.width; ++u) tile_of_column.push_back(static_cast<std::uint32_t>(u / tile));
  for (int v = 0; v < camera.height; ++v) tile_of_row.push_back(static_cast<std::uint32_t>((v / tile) * tiles_x));

  const Eigen::Matrix3f R = T_reference_current.linear().cast<float>();
  const Eigen::Vector3f translation = T_reference_current.translation().cast<float>();
  const std::vector<std::uint8_t>* mask = options.reference_mask;
  Comparison c{current,
               reference,
               {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)},
               {translation.x(), translation.y(), translation.z()},
               static_cast<float>(camera.fx),
               static_cast<float>(camera.fy),
               static_cast<float>(camera.cx),
               static_cast<float>(camera.cy),
               static_cast<float>(camera.width) - 0.5f,
               static_cast<float>(camera.height) - 0.5f,
               !camera.distortion.is_zero(),
               DistortionF(camera.distortion),
               camera.width,
               mask != nullptr ? mask->data() : reference.valid.data(),
               mask != nullptr && options.invert_mask,
               DepthClassifier(options, camera.fx),
               tile_of_column.data(),
               tile_of_row.data()};
  Tally tally;
  tally.samples = options.samples;
  if (tally.samples != nullptr) tally.samples->clear();
  tally.tile_consistent.assign(static_cast<std::size_t>(tiles_x * tiles_y), 0);
  tally.tile_near.assign(tally.tile_consistent.size(), 0);

  const bool grid = current.organized();
  const std::size_t rows = grid ? current.height : 1;
  const std::size_t cols = grid ? current.width : current.size();
  const std::size_t step = grid ? stride : 1;
  const std::size_t per_row = (cols + step - 1) / step;  // points compared per row
  auto chunk = std::make_unique<Chunk>();
  for (std::size_t row = 0; row < rows; row += step) {
    for (std::size_t k = 0; k < per_row; k += kChunk) {
      compare_chunk(c, row * cols + k * step, step, std::min(kChunk, per_row - k), *chunk, tally);
    }
  }

  ConsistencyCounts counts;
  counts.consistent = lanes_sum(tally.consistent);
  counts.near_miss = lanes_sum(tally.near_miss);
  counts.unrelated = lanes_sum(tally.unrelated);
  counts.outside = lanes_sum(tally.outside);
  counts.compared = counts.consistent + counts.near_miss + counts.unrelated;
  counts.sum_sq_residual_m2 = tally.sum_sq_residual_m2;
  for (std::size_t k = 0; k < tally.tile_consistent.size(); ++k) {
    const std::size_t n = tally.tile_consistent[k] + tally.tile_near[k];
    if (n < options.min_tile_points) continue;
    ++counts.tiles_judged;
    counts.tiles_agreeing += tally.tile_consistent[k] >= options.tile_agreement * static_cast<double>(n);
  }
  return counts;
}

}  // namespace recal
