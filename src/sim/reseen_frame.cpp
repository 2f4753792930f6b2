#include "recal/sim/reseen_frame.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/sim/random.hpp"

namespace recal::sim {
namespace {

constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();
constexpr double kSqrt2 = 1.4142135623730951;

// A source pixel seen from the current camera: its position in the current image [px] and 1/z [1/m] there.
// inv_z is NaN for a pixel that has no depth or does not project (behind the camera, outside the lens model).
struct Projected {
  float u, v, inv_z;
};

// The z-buffer entry of a target pixel: the depth's float bits above (for positive floats the bit pattern orders
// like the value), the source pixel whose IR and colour it takes below. The smallest key wins, so the result does not
// depend on the order of the writes.
std::uint64_t make_key(float z_m, std::uint32_t source) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &z_m, sizeof bits);
  return (static_cast<std::uint64_t>(bits) << 32) | source;
}

float key_depth_m(std::uint64_t key) {
  const auto bits = static_cast<std::uint32_t>(key >> 32);
  float z = 0.0f;
  std::memcpy(&z, &bits, sizeof z);
  return z;
}

void keep_nearest(std::atomic<std::uint64_t>& slot, std::uint64_t key) {
  std::uint64_t current = slot.load(std::memory_order_relaxed);
  while (key < current && !slot.compare_exchange_weak(current, key, std::memory_order_relaxed)) {
  }
}

// The four corners of a 2x2 cell, a = (u, v), b = (u+1, v), c = (u, v+1), d = (u+1, v+1), are split into two
// triangles along the b-c diagonal, (a, b, c) and (b, d, c), or along a-d, (a, b, d) and (a, d, c).
struct CellTriangles {
  bool diagonal_ad = false;
  bool first = false, second = false;  ///< which of the two triangles lie on one surface
};
// The corners (a, b, c, d = 0..3) of each triangle: [diagonal_ad][first or second].
constexpr int kTriangle[2][2][3] = {{{0, 1, 2}, {1, 3, 2}}, {{0, 1, 3}, {0, 3, 2}}};

class Raster {
 public:
  Raster(int width, int height, double max_side_px, std::vector<std::atomic<std::uint64_t>>& zbuffer)
      : width_(width), height_(height), max_side2_(max_side_px * max_side_px), zbuffer_(zbuffer) {}

  // Every target pixel centre inside the triangle gets the perspective-correct depth (1/z is affine in the image
  // of a plane) and the nearest vertex as its source.
  void triangle(const Projected* p, const std::uint32_t* source) const {
    const double u0 = p[0].u, v0 = p[0].v, u1 = p[1].u, v1 = p[1].v, u2 = p[2].u, v2 = p[2].v;
    auto side2 = [](double du, double dv) { return du * du + dv * dv; };
    if (side2(u1 - u0, v1 - v0) > max_side2_ || side2(u2 - u1, v2 - v1) > max_side2_ ||
        side2(u0 - u2, v0 - v2) > max_side2_) {
      return;
    }
    const double area2 = (u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0);
    if (std::abs(area2) < 1e-9) return;
    // A pixel centre on a side belongs to the triangles on both sides, with a tolerance above the rounding of the
    // projection (~3e-5 px in float): no cracks between triangles, a pixel on the image border keeps its own sample,
    // and the z-buffer settles the double write.
    constexpr double kInside = -1e-3;
    const int u_lo = std::max(0, static_cast<int>(std::ceil(std::min({u0, u1, u2}) - 1e-4)));
    const int u_hi = std::min(width_ - 1, static_cast<int>(std::floor(std::max({u0, u1, u2}) + 1e-4)));
    const int v_lo = std::max(0, static_cast<int>(std::ceil(std::min({v0, v1, v2}) - 1e-4)));
    const int v_hi = std::min(height_ - 1, static_cast<int>(std::floor(std::max({v0, v1, v2}) + 1e-4)));
    for (int y = v_lo; y <= v_hi; ++y) {
      for (int x = u_lo; x <= u_hi; ++x) {
        const double w0 = ((u1 - x) * (v2 - y) - (u2 - x) * (v1 - y)) / area2;
        const double w1 = ((u2 - x) * (v0 - y) - (u0 - x) * (v2 - y)) / area2;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < kInside || w1 < kInside || w2 < kInside) continue;
        const double inv_z = w0 * p[0].inv_z + w1 * p[1].inv_z + w2 * p[2].inv_z;
        if (!(inv_z > 0.0)) continue;
        const int nearest = w0 >= w1 ? (w0 >= w2 ? 0 : 2) : (w1 >= w2 ? 1 : 2);
        write(x, y, static_cast<float>(1.0 / inv_z), source[nearest]);
      }
    }
  }

  // A sample with no neighbour on its surface covers the pixel it falls in.
  void point(const Projected& p, std::uint32_t source) const {
    const int x = static_cast<int>(std::lround(p.u)), y = static_cast<int>(std::lround(p.v));
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    write(x, y, 1.0f / p.inv_z, source);
  }

 private:
  void write(int x, int y, float z_m, std::uint32_t source) const {
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
    keep_nearest(zbuffer_[i], make_key(z_m, source));
  }

  int width_, height_;
  double max_side2_;
  std::vector<std::atomic<std::uint64_t>>& zbuffer_;
};

void check_size(int width, int height, int w, int h, const char* what) {
  if (width != w || height != h) {
    throw Error(std::string("reseen frame: the ") + what + " image is " + std::to_string(width) + "x" +
                std::to_string(height) + " but the camera is " + std::to_string(w) + "x" + std::to_string(h));
  }
}

void check_options(const ReseenOptions& o) {
  auto finite_non_negative = [](double x) { return std::isfinite(x) && x >= 0.0; };
  if (!finite_non_negative(o.noise_scale) || !finite_non_negative(o.edge_noise_sigmas) ||
      !finite_non_negative(o.edge_step_per_px) || !(o.max_triangle_side_px > 0.0) ||
      !std::isfinite(o.max_triangle_side_px) || o.num_threads < 0) {
    throw Error(
        "reseen frame options: noise_scale, edge_noise_sigmas and edge_step_per_px must be finite and >= 0, "
        "max_triangle_side_px finite and > 0, num_threads >= 0",
        ErrorKind::kUsage);
  }
}

}  // namespace

ReseenFrameWarper::ReseenFrameWarper(const Calibration& calibration) : calibration_(calibration) {
  calibration_.validate("reseen frame calibration");
  rays_ = RayTable(calibration_.camera);
  depth_m_.assign(65536, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t raw = 0; raw < depth_m_.size(); ++raw) {
    if (calibration_.is_valid_depth(static_cast<std::uint16_t>(raw))) {
      depth_m_[raw] = static_cast<float>(static_cast<double>(raw) * calibration_.depth_scale_m);
    }
  }
  if (!std::isnan(depth_m_[0])) {
    if (calibration_.invalid_depth_values.empty()) {
      throw Error("reseen frame calibration",
                  "has no raw code for a pixel without depth (0 is a valid depth and "
                  "invalid_depth_values is empty)");
    }
    invalid_ = calibration_.invalid_depth_values.front();
  }
  // The lens model is trusted on the part of the normalised plane the image covers (plus a few pixels): beyond
  // it the distortion polynomial may fold far-off points back into the image.
  const auto [x_lo, x_hi] = std::minmax_element(rays_.x().begin(), rays_.x().end());
  const auto [y_lo, y_hi] = std::minmax_element(rays_.y().begin(), rays_.y().end());
  const double margin_x = 3.0 * (*x_hi - *x_lo) / calibration_.camera.width;
  const double margin_y = 3.0 * (*y_hi - *y_lo) / calibration_.camera.height;
  x_min_ = *x_lo - margin_x;
  x_max_ = *x_hi + margin_x;
  y_min_ = *y_lo - margin_y;
  y_max_ = *y_hi + margin_y;
}

Frame ReseenFrameWarper::warp(const Frame& frame, const Eigen::Isometry3d& T_reference_current,
                              const ReseenOptions& options) const {
  check_options(options);
  if (!is_rigid(T_reference_current.matrix())) {
    throw Error("reseen frame: T_reference_current is not a rigid transform", ErrorKind::kUsage);
  }
  const Intrinsics& camera = calibration_.camera;
  const int width = camera.width, height = camera.height;
  check_size(frame.depth.width, frame.depth.height, width, height, "depth");
  if (frame.ir) check_size(frame.ir->width, frame.ir->height, width, height, "IR");
  if (frame.color) check_size(frame.color->width, frame.color->height, width, height, "colour");
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const int threads = options.num_threads == 0 ? omp_get_max_threads() : options.num_threads;

  // --- every valid pixel in the current camera ---
  const Eigen::Isometry3d T_current_reference = T_reference_current.inverse();
  const Eigen::Matrix3d R = T_current_reference.linear();
  const Eigen::Vector3d t = T_current_reference.translation();
  const Distortion& lens = camera.distortion;
  const bool rational = lens.k4 != 0.0 || lens.k5 != 0.0 || lens.k6 != 0.0;
  std::vector<Projected> projected(pixels);
  std::vector<float> source_z(pixels);  // z in the reference camera [m], NaN where invalid
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      const float z = depth_m_[frame.depth.pixels[i]];
      source_z[i] = z;
      projected[i] = {0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN()};
      if (std::isnan(z)) continue;
      const Eigen::Vector3d p = R * (static_cast<double>(z) * rays_.ray(u, v).cast<double>()) + t;
      if (p.z() <= 1e-6) continue;
      double x = p.x() / p.z(), y = p.y() / p.z();
      if (x < x_min_ || x > x_max_ || y < y_min_ || y > y_max_) continue;
      distort_in_place(lens, rational, x, y);
      projected[i] = {static_cast<float>(camera.fx * x + camera.cx), static_cast<float>(camera.fy * y + camera.cy),
                      static_cast<float>(1.0 / p.z())};
    }
  }

  // --- which neighbours lie on one surface (decided on the reference image) ---
  const double sigmas = options.edge_noise_sigmas * kSqrt2;
  auto same_surface = [&](std::size_t i, std::size_t j, double distance_px) {
    const double zi = source_z[i], zj = source_z[j], z = 0.5 * (zi + zj);
    return std::abs(zi - zj) <=
           sigmas * calibration_.depth_noise.sigma_m(z) + options.edge_step_per_px * z * distance_px;
  };
  auto usable = [&](std::size_t i) { return !std::isnan(projected[i].inv_z); };
  const int cells_x = std::max(0, width - 1), cells_y = std::max(0, height - 1);
  std::vector<CellTriangles> cells(static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y));
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int v = 0; v < cells_y; ++v) {
    for (int u = 0; u < cells_x; ++u) {
      const std::size_t a = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      const std::size_t b = a + 1, c = a + static_cast<std::size_t>(width), d = c + 1;
      const bool ok_a = usable(a), ok_b = usable(b), ok_c = usable(c), ok_d = usable(d);
      CellTriangles& cell =
          cells[static_cast<std::size_t>(v) * static_cast<std::size_t>(cells_x) + static_cast<std::size_t>(u)];
      // Split along the diagonal with the smaller depth step (it follows a crease instead of cutting it), or the one
      // that leaves a triangle when a corner is missing.
      if (ok_a && ok_b && ok_c && ok_d) {
        cell.diagonal_ad = std::abs(source_z[a] - source_z[d]) < std::abs(source_z[b] - source_z[c]);
      } else {
        cell.diagonal_ad = !ok_b || !ok_c;
      }
      const std::size_t corner[4] = {a, b, c, d};
      auto on_one_surface = [&](const int* triangle) {
        for (int k = 0; k < 3; ++k) {
          if (!usable(corner[triangle[k]])) return false;
        }
        for (int k = 0; k < 3; ++k) {
          const int i = triangle[k], j = triangle[(k + 1) % 3];
          if (!same_surface(corner[i], corner[j], i + j == 3 ? kSqrt2 : 1.0)) return false;  // a-d, b-c: diagonals
        }
        return true;
      };
      cell.first = on_one_surface(kTriangle[cell.diagonal_ad][0]);
      cell.second = on_one_surface(kTriangle[cell.diagonal_ad][1]);
    }
  }

  // --- rasterise the triangles, and the samples that belong to none, into the z-buffer ---
  std::vector<std::atomic<std::uint64_t>> zbuffer(pixels);
  for (std::atomic<std::uint64_t>& slot : zbuffer) slot.store(kEmpty, std::memory_order_relaxed);
  const Raster raster(width, height, options.max_triangle_side_px, zbuffer);
  auto cell_at = [&](int cu, int cv) -> const CellTriangles* {
    if (cu < 0 || cv < 0 || cu >= cells_x || cv >= cells_y) return nullptr;
    return &cells[static_cast<std::size_t>(cv) * static_cast<std::size_t>(cells_x) + static_cast<std::size_t>(cu)];
  };
  auto in_a_triangle = [&](int u, int v) {
    // The pixel is corner d of cell (u-1, v-1), c of (u, v-1), b of (u-1, v) and a of (u, v).
    const int offsets[4][3] = {{-1, -1, 3}, {0, -1, 2}, {-1, 0, 1}, {0, 0, 0}};
    for (const auto& o : offsets) {
      const CellTriangles* cell = cell_at(u + o[0], v + o[1]);
      if (!cell) continue;
      for (int k = 0; k < 2; ++k) {
        if (!(k == 0 ? cell->first : cell->second)) continue;
        const int* corners = kTriangle[cell->diagonal_ad][k];
        if (corners[0] == o[2] || corners[1] == o[2] || corners[2] == o[2]) return true;
      }
    }
    return false;
  };
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      if (usable(i) && !in_a_triangle(u, v)) raster.point(projected[i], static_cast<std::uint32_t>(i));
      const CellTriangles* cell = cell_at(u, v);
      if (!cell) continue;
      const std::size_t corner[4] = {i, i + 1, i + static_cast<std::size_t>(width),
                                     i + static_cast<std::size_t>(width) + 1};
      for (int k = 0; k < 2; ++k) {
        if (!(k == 0 ? cell->first : cell->second)) continue;
        const int* corners = kTriangle[cell->diagonal_ad][k];
        const Projected p[3] = {projected[corner[corners[0]]], projected[corner[corners[1]]],
                                projected[corner[corners[2]]]};
        const std::uint32_t source[3] = {static_cast<std::uint32_t>(corner[corners[0]]),
                                         static_cast<std::uint32_t>(corner[corners[1]]),
                                         static_cast<std::uint32_t>(corner[corners[2]])};
        raster.triangle(p, source);
      }
    }
  }

  // --- fresh noise, quantisation, validity; IR and colour of the winning sample ---
  Frame out;
  out.index = frame.index;
  out.timestamp_s = frame.timestamp_s;
  out.depth = DepthImage(width, height, invalid_);
  if (frame.ir) out.ir = IrImage(width, height, 0);
  if (frame.color) out.color = ColorImage(width, height, Rgb8{0, 0, 0});
  const std::uint64_t frame_stream = hash_keys(options.seed, options.frame_key);
  const double scale = calibration_.depth_scale_m;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      const std::uint64_t key = zbuffer[i].load(std::memory_order_relaxed);
      if (key == kEmpty) continue;
      // IR and colour are dense, as the sensor's: they stay where the depth below becomes invalid.
      const auto source = static_cast<std::size_t>(key & 0xffffffffULL);
      if (frame.ir) out.ir->pixels[i] = frame.ir->pixels[source];
      if (frame.color) out.color->pixels[i] = frame.color->pixels[source];
      double z = key_depth_m(key);
      if (options.noise) {
        RandomStream random = RandomStream::from_mixed(hash_keys(frame_stream, i));
        z += options.noise_scale * calibration_.depth_noise.sigma_m(z) * random.gaussian();
      }
      const double raw = std::round(z / scale);
      if (!(raw >= 0.0 && raw <= 65535.0)) continue;
      const auto code = static_cast<std::uint16_t>(raw);
      if (std::isnan(depth_m_[code])) continue;
      out.depth.pixels[i] = code;
    }
  }
  return out;
}

Frame reseen_frame(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_reference_current,
                   const ReseenOptions& options) {
  return ReseenFrameWarper(calibration).warp(frame, T_reference_current, options);
}

}  // namespace recal::sim
