#include "recal/sim/renderer.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "recal/core/error.hpp"
#include "recal/sim/random.hpp"

namespace recal::sim {
namespace {

constexpr double kNearZ = 1e-3;  // [m] hits closer than this to the camera plane are ignored
constexpr float kMiss = std::numeric_limits<float>::infinity();

// A primitive prepared for one camera pose.
struct Prepared {
  Shape shape;
  Eigen::Matrix3d R_shape_camera;  // camera-frame directions -> shape frame
  Eigen::Vector3d origin_shape;    // the camera centre in the shape frame
  Eigen::Matrix3d R_camera_shape;
  double x0, x1, y0, y1;           // bounds of the primitive on the normalised image plane (x/z, y/z)
  double z_min;                    // smallest camera-frame depth of its (clipped) bounds
  const PlacedPrimitive* source;
  TextureSampler texture;

  explicit Prepared(const PlacedPrimitive& placed) : shape(placed.shape), source(&placed), texture(placed.material) {}
};

// Projects the primitive's bounding box, clipped to z >= kNearZ, onto the plane z = 1. The projection of a convex
// body is inside the bounds of its projected vertices, so the rectangle is conservative. False when the box is
// entirely behind the camera.
bool project_bounds(const Eigen::Isometry3d& T_camera_shape, const Eigen::Vector3d& half, Prepared& p) {
  std::array<Eigen::Vector3d, 8> corner;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d local((k & 1) ? half.x() : -half.x(), (k & 2) ? half.y() : -half.y(),
                                (k & 4) ? half.z() : -half.z());
    corner[k] = T_camera_shape * local;
  }
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, z_min = 1e300;
  bool any = false;
  auto include = [&](const Eigen::Vector3d& c) {
    x0 = std::min(x0, c.x() / c.z());
    x1 = std::max(x1, c.x() / c.z());
    y0 = std::min(y0, c.y() / c.z());
    y1 = std::max(y1, c.y() / c.z());
    z_min = std::min(z_min, c.z());
    any = true;
  };
  for (int k = 0; k < 8; ++k) {
    if (corner[k].z() >= kNearZ) include(corner[k]);
    for (int bit : {1, 2, 4}) {  // the 12 edges, each visited from its lower corner
      if (k & bit) continue;
      const Eigen::Vector3d& a = corner[k];
      const Eigen::Vector3d& b = corner[k | bit];
      if ((a.z() < kNearZ) != (b.z() < kNearZ)) {
        const double s = (kNearZ - a.z()) / (b.z() - a.z());
        include(a + s * (b - a));
      }
    }
  }
  if (!any) return false;
  p.x0 = x0;
  p.x1 = x1;
  p.y0 = y0;
  p.y1 = y1;
  p.z_min = std::max(z_min, kNearZ);
  return true;
}

// Pass-1 result of one pixel's centre ray.
struct CentreSample {
  float z;  // kMiss when the ray hit nothing
  float cos_theta;
  float amplitude;
  float nx, ny, nz;  // camera-frame normal
  std::int32_t prim;
};

struct CastHit {
  double t = 0.0;
  int prim = -1;
  ShapeHit local;
};

// Nearest hit along d = (rx, ry, 1) among the tile's candidates (sorted by z_min).
bool cast_ray(const std::vector<Prepared>& prims, const std::uint16_t* ids, std::size_t count, double rx, double ry,
              CastHit& best) {
  const Eigen::Vector3d d(rx, ry, 1.0);
  best.t = std::numeric_limits<double>::infinity();
  best.prim = -1;
  for (std::size_t k = 0; k < count; ++k) {
    const Prepared& p = prims[ids[k]];
    if (p.z_min >= best.t) break;
    if (rx < p.x0 || rx > p.x1 || ry < p.y0 || ry > p.y1) continue;
    ShapeHit h;
    if (intersect(p.shape, p.origin_shape, p.R_shape_camera * d, kNearZ, best.t, h)) {
      best.t = h.t;
      best.prim = ids[k];
      best.local = h;
    }
  }
  return best.prim >= 0;
}

// What the sensor sees at a hit: depth, incidence and the expected (noise-free) IR amplitude.
struct Surface {
  double z = 0.0;
  double cos_theta = 1.0;
  double amplitude = 0.0;
  Eigen::Vector3d normal_camera = Eigen::Vector3d::UnitZ();
};

Surface shade(const Prepared& p, const CastHit& hit, double rx, double ry, const SensorModel& sensor,
              double focal_px) {
  Surface s;
  const Eigen::Vector3d d(rx, ry, 1.0);
  const double d_squared = d.squaredNorm();
  const double inv_d_norm = 1.0 / std::sqrt(d_squared);
  s.z = hit.t;
  s.normal_camera = p.R_camera_shape * hit.local.normal;
  s.cos_theta = std::min(1.0, std::abs(s.normal_camera.dot(d)) * inv_d_norm);
  const double range = hit.t / inv_d_norm;
  // The pixel's footprint on the surface: range / focal length, stretched by the slant (geometric mean of the
  // two axes of the footprint ellipse).
  const double footprint = range / (focal_px * std::sqrt(std::max(s.cos_theta, 0.05)));
  const double albedo = p.texture.albedo(hit.local.s, hit.local.u, footprint);
  // Active illumination: Lambertian return albedo cos(theta) / r^2, with fall-off cos(alpha)^n away from the
  // optical axis (cos(alpha) = 1 / |d|).
  const double lambert = sensor.ir_gain * albedo * s.cos_theta;
  s.amplitude = sensor.ir_falloff_exponent == 2.0
                    ? lambert / (range * range * d_squared)
                    : lambert / (range * range) * std::pow(inv_d_norm, sensor.ir_falloff_exponent);
  return s;
}

// Single-bounce multipath: light the camera throws on a nearby surface B reaches the point A indirectly, returns
// late and pulls the measured range towards the longer path (two-path mixing as analysed for ToF cameras by
// Fuchs 2010, "Multipath interference compensation in time-of-flight camera images"). For Lambertian surfaces the
// indirect/direct irradiance ratio at A is rho_B (r_A / r_B)^2 cos(theta_B) / cos(theta_A) times the cosine-
// weighted fraction of A's hemisphere that B fills; that fraction is estimated with seven rays (the normal and six
// at 60 degrees) and a smooth decay exp(-s / multipath_length_m) with the distance s to B stands in for B's
// shrinking solid angle. Returns the range bias [m] (>= 0).
double multipath_bias(const std::vector<Prepared>& prims, const Eigen::Vector3d& point_a,
                      const Eigen::Vector3d& normal_a, double cos_a, const SensorModel& sensor, double focal_px) {
  const double reach = 4.0 * sensor.multipath_length_m;
  const Eigen::Vector3d t1 = normal_a.unitOrthogonal(), t2 = normal_a.cross(t1);
  const double r_a = point_a.norm();
  double ratio_sum = 0.0, weighted_excess = 0.0, weight_sum = 0.0;
  for (int k = 0; k < 7; ++k) {
    const double phi = k * (6.283185307179586 / 6.0);
    const Eigen::Vector3d direction =
        k == 0 ? normal_a : Eigen::Vector3d(0.5 * normal_a + 0.8660254037844386 * (std::cos(phi) * t1 + std::sin(phi) * t2));
    const double weight = k == 0 ? 1.0 : 0.5;  // cosine at A
    weight_sum += weight;
    CastHit best;
    best.t = reach;
    for (std::size_t j = 0; j < prims.size(); ++j) {
      const Prepared& p = prims[j];
      ShapeHit h;
      if (intersect(p.shape, p.R_shape_camera * point_a + p.origin_shape, p.R_shape_camera * direction, 1e-4, best.t, h)) {
        best.t = h.t;
        best.prim = static_cast<int>(j);
        best.local = h;
      }
    }
    if (best.prim < 0) continue;
    const double s = best.t;
    const Eigen::Vector3d point_b = point_a + s * direction;
    const Prepared& p = prims[static_cast<std::size_t>(best.prim)];
    const double r_b = point_b.norm();
    const double cos_b = std::abs((p.R_camera_shape * best.local.normal).dot(point_b)) / r_b;
    const double albedo_b = p.texture.albedo(best.local.s, best.local.u, r_b / focal_px);
    const double ratio = weight * sensor.multipath_strength * albedo_b * cos_b / std::max(cos_a, 0.05) *
                         (r_a / r_b) * (r_a / r_b) * std::exp(-s / sensor.multipath_length_m);
    ratio_sum += ratio;
    // Path camera -> B -> A -> camera is r_b + s + r_a against 2 r_a for the direct return.
    weighted_excess += ratio * 0.5 * (r_b + s - r_a);
  }
  if (weight_sum <= 0.0 || ratio_sum <= 0.0) return 0.0;
  ratio_sum /= weight_sum;
  weighted_excess /= weight_sum;
  return weighted_excess / (1.0 + ratio_sum);
}

}  // namespace

Renderer::Renderer(const Intrinsics& intrinsics, const SensorModel& sensor) : sensor_(sensor), rays_(intrinsics) {
  sensor_.validate("sensor model");
  tiles_x_ = (intrinsics.width + kTile - 1) / kTile;
  tiles_y_ = (intrinsics.height + kTile - 1) / kTile;
  // Rays inside a tile may be jittered (lateral noise, clamped to 3 sigma) and sub-sampled (+-0.25 px), so each
  // tile's bounds cover its pixels grown by that margin.
  const int margin = static_cast<int>(std::ceil(3.0 * sensor_.lateral_noise_px + 0.25)) + 1;
  tile_bounds_.resize(static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_));
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      TileBounds b{1e30f, -1e30f, 1e30f, -1e30f};
      const int u0 = std::max(0, tx * kTile - margin), u1 = std::min(intrinsics.width - 1, tx * kTile + kTile - 1 + margin);
      const int v0 = std::max(0, ty * kTile - margin), v1 = std::min(intrinsics.height - 1, ty * kTile + kTile - 1 + margin);
      for (int v = v0; v <= v1; ++v) {
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector3f r = rays_.ray(u, v);
          b.x0 = std::min(b.x0, r.x());
          b.x1 = std::max(b.x1, r.x());
          b.y0 = std::min(b.y0, r.y());
          b.y1 = std::max(b.y1, r.y());
        }
      }
      tile_bounds_[static_cast<std::size_t>(ty * tiles_x_ + tx)] = b;
    }
  }
}

// One render() call, in stages: prepare the primitives for the pose, cull them per tile, cast every pixel's centre
// ray (pass 1), then measure every pixel as the sensor would (pass 2).
class Renderer::FrameRender {
 public:
  // Throws recal::Error (kUsage) for invalid options.
  FrameRender(const Renderer& renderer, const RenderOptions& options);

  // The primitives in the camera frame with their bounds on the image plane; those behind the camera are dropped.
  void prepare_primitives(const SceneSnapshot& scene, const Eigen::Isometry3d& T_room_camera);
  // Per tile: the primitives whose bounds overlap it, nearest first (ties by index, so the order is total).
  void cull_tiles();
  // Pass 1: the pixel-centre ray of every pixel.
  void cast_centre_rays();
  // Pass 2: mixed pixels, lateral and axial noise, validity, IR noise.
  RenderResult measure_pixels() const;

 private:
  // What pass 2 has of one pixel before the noise: the centre ray's hit, changed at depth edges.
  struct Measurement {
    bool hit = false;
    bool removed = false;  // by the edge filter
    bool person = false;   // a person contributes to the measurement
    bool mixed = false;    // the footprint mixes surfaces at different depths
    double z = 0.0, cos_theta = 0.0, amplitude = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // camera frame; zero: the centre ray's
  };

  std::size_t tile_of(int u, int v) const {
    return static_cast<std::size_t>((v / kTile) * renderer_.tiles_x_ + (u / kTile));
  }
  RenderResult allocate_result() const;
  void measure_pixel(int u, int v, std::uint64_t frame_stream, RenderResult& result) const;
  bool on_depth_edge(int u, int v, float z_centre) const;
  void mix_footprint(int u, int v, double jitter_u, double jitter_v, double filter_variate, Measurement& m) const;
  void measure_jittered(int u, int v, double jitter_u, double jitter_v, Measurement& m) const;
  void add_multipath(std::size_t i, Measurement& m) const;
  void record(std::size_t i, const Measurement& m, double depth_variate, double ir_variate,
              RenderResult& result) const;

  const Renderer& renderer_;
  const RenderOptions& options_;
  SensorModel sensor_;  // the renderer's, with the call's IR gain and noise scales
  int width_, height_;
  std::size_t pixels_;
  double focal_px_;
  int threads_ = 1;
  std::vector<Prepared> prims_;
  std::vector<std::uint32_t> tile_begin_;  // tile t's primitives are tile_ids_[tile_begin_[t], tile_begin_[t + 1])
  std::vector<std::uint16_t> tile_ids_;
  // One record per pixel (array of structs: pass 2 reads all fields of a pixel together). Every record is written
  // in pass 1, so the buffer is left uninitialised.
  std::unique_ptr<CentreSample[]> centre_;
};

Renderer::FrameRender::FrameRender(const Renderer& renderer, const RenderOptions& options)
    : renderer_(renderer),
      options_(options),
      sensor_(renderer.sensor_),
      width_(renderer.rays_.width()),
      height_(renderer.rays_.height()),
      pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_)),
      focal_px_(0.5 * (renderer.intrinsics().fx + renderer.intrinsics().fy)) {
  if (options.num_threads < 0) throw Error("render: num_threads must be >= 0", ErrorKind::kUsage);
  if (!(options.ir_gain_scale > 0) || !(options.noise_scale >= 0)) {
    throw Error("render: ir_gain_scale must be > 0 and noise_scale >= 0", ErrorKind::kUsage);
  }
  sensor_.ir_gain *= options.ir_gain_scale;
  sensor_.noise_scale *= options.noise_scale;
  threads_ = options.num_threads == 0 ? omp_get_max_threads() : options.num_threads;
}

void Renderer::FrameRender::prepare_primitives(const SceneSnapshot& scene, const Eigen::Isometry3d& T_room_camera) {
  const Eigen::Isometry3d T_camera_room = T_room_camera.inverse();
  prims_.reserve(scene.primitives.size());
  for (const PlacedPrimitive& placed : scene.primitives) {
    Prepared p(placed);
    const Eigen::Isometry3d T_camera_shape = T_camera_room * placed.T_room_shape;
    if (!project_bounds(T_camera_shape, placed.shape.local_bounds(), p)) continue;
    p.R_camera_shape = T_camera_shape.linear();
    p.R_shape_camera = p.R_camera_shape.transpose();
    p.origin_shape = -(p.R_shape_camera * T_camera_shape.translation());
    prims_.push_back(p);
  }
}

void Renderer::FrameRender::cull_tiles() {
  const std::vector<TileBounds>& tile_bounds = renderer_.tile_bounds_;
  tile_begin_.assign(tile_bounds.size() + 1, 0);
  tile_ids_.reserve(tile_bounds.size() * 8);
  std::vector<TileBounds> prim_bounds(prims_.size());  // compact copy: the culling loop touches nothing else
  for (std::size_t k = 0; k < prims_.size(); ++k) {
    prim_bounds[k] = TileBounds{static_cast<float>(prims_[k].x0), static_cast<float>(prims_[k].x1),
                                static_cast<float>(prims_[k].y0), static_cast<float>(prims_[k].y1)};
  }
  for (std::size_t t = 0; t < tile_bounds.size(); ++t) {
    const TileBounds& b = tile_bounds[t];
    const std::size_t first = tile_ids_.size();
    for (std::size_t k = 0; k < prims_.size(); ++k) {
      const TileBounds& p = prim_bounds[k];
      if (p.x1 < b.x0 || p.x0 > b.x1 || p.y1 < b.y0 || p.y0 > b.y1) continue;
      tile_ids_.push_back(static_cast<std::uint16_t>(k));
    }
    std::sort(tile_ids_.begin() + static_cast<std::ptrdiff_t>(first), tile_ids_.end(),
              [&](std::uint16_t a, std::uint16_t c) {
                return prims_[a].z_min < prims_[c].z_min || (prims_[a].z_min == prims_[c].z_min && a < c);
              });
    tile_begin_[t + 1] = static_cast<std::uint32_t>(tile_ids_.size());
  }
}

void Renderer::FrameRender::cast_centre_rays() {
  centre_.reset(new CentreSample[pixels_]);
  const std::vector<float>& ray_x = renderer_.rays_.x();
  const std::vector<float>& ray_y = renderer_.rays_.y();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads_)
  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) {
      const std::size_t i =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u);
      const std::size_t tile = tile_of(u, v);
      CastHit hit;
      const double rx = ray_x[i], ry = ray_y[i];
      CentreSample& c = centre_[i];
      if (!cast_ray(prims_, tile_ids_.data() + tile_begin_[tile], tile_begin_[tile + 1] - tile_begin_[tile], rx, ry,
                    hit)) {
        c = CentreSample{kMiss, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, -1};
        continue;
      }
      const Surface s = shade(prims_[static_cast<std::size_t>(hit.prim)], hit, rx, ry, sensor_, focal_px_);
      c.z = static_cast<float>(s.z);
      c.cos_theta = static_cast<float>(s.cos_theta);
      c.amplitude = static_cast<float>(s.amplitude);
      c.nx = static_cast<float>(s.normal_camera.x());
      c.ny = static_cast<float>(s.normal_camera.y());
      c.nz = static_cast<float>(s.normal_camera.z());
      c.prim = hit.prim;
    }
  }
}

RenderResult Renderer::FrameRender::allocate_result() const {
  RenderResult result;
  result.frame.depth = DepthImage(width_, height_, sensor_.invalid_depth);
  result.frame.ir = IrImage(width_, height_, 0);
  result.people_mask = GrayImage(width_, height_, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (options_.float_depth) result.depth_m = Image<float>(width_, height_, nan);
  if (options_.true_depth) result.true_depth_m = Image<float>(width_, height_, nan);
  if (options_.labels) {
    result.group = Image<std::uint8_t>(width_, height_, 0);
    result.object_id = Image<std::uint16_t>(width_, height_, 0);
    result.mixed_mask = GrayImage(width_, height_, 0);
  }
  return result;
}

RenderResult Renderer::FrameRender::measure_pixels() const {
  RenderResult result = allocate_result();
  const std::uint64_t frame_stream = hash_keys(options_.seed, options_.frame_key);  // per-pixel streams branch off it
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads_)
  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) measure_pixel(u, v, frame_stream, result);
  }
  return result;
}

void Renderer::FrameRender::measure_pixel(int u, int v, std::uint64_t frame_stream, RenderResult& result) const {
  const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u);
  RandomStream random = RandomStream::from_mixed(hash_keys(frame_stream, i));
  // Variates are drawn in a fixed order, so one setting never reshuffles another's noise.
  double depth_variate, ir_variate;
  random.gaussian_pair(depth_variate, ir_variate);
  const double filter_variate = random.uniform();

  const CentreSample& c = centre_[i];
  const double sigma_lateral = sensor_.lateral_noise_px;
  const bool check_edges = sensor_.flying_pixels || sigma_lateral > 0.0;
  const bool edge = check_edges && on_depth_edge(u, v, c.z);

  // Lateral jitter is drawn last and only where it is used (edge pixels).
  double jitter_u = 0.0, jitter_v = 0.0;
  if (edge && sigma_lateral > 0.0) {
    random.gaussian_pair(jitter_u, jitter_v);
    jitter_u = std::clamp(sigma_lateral * jitter_u, -3 * sigma_lateral, 3 * sigma_lateral);
    jitter_v = std::clamp(sigma_lateral * jitter_v, -3 * sigma_lateral, 3 * sigma_lateral);
  }

  Measurement m;
  m.hit = c.prim >= 0;
  m.person = m.hit && prims_[static_cast<std::size_t>(c.prim)].source->group == SurfaceGroup::kPerson;
  m.z = c.z;
  m.cos_theta = c.cos_theta;
  m.amplitude = c.amplitude;
  if (edge && sensor_.flying_pixels) {
    mix_footprint(u, v, jitter_u, jitter_v, filter_variate, m);
  } else if (m.hit && sigma_lateral > 0.0 && edge) {
    measure_jittered(u, v, jitter_u, jitter_v, m);
  }
  if (m.hit && sensor_.multipath && !m.mixed) add_multipath(i, m);
  record(i, m, depth_variate, ir_variate, result);
}

// Whether a neighbour's centre ray hits at a depth that differs by more than the edge jump (or hits where this one
// misses, or the reverse).
bool Renderer::FrameRender::on_depth_edge(int u, int v, float z_centre) const {
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int nu = u + du, nv = v + dv;
      if ((du == 0 && dv == 0) || nu < 0 || nv < 0 || nu >= width_ || nv >= height_) continue;
      const float zn = centre_[static_cast<std::size_t>(nv) * static_cast<std::size_t>(width_) +
                               static_cast<std::size_t>(nu)].z;
      if (std::isinf(zn) != std::isinf(z_centre) ||
          (!std::isinf(zn) && std::abs(zn - z_centre) > sensor_.edge_depth_jump_m)) {
        return true;
      }
    }
  }
  return false;
}

// The pixel's footprint straddles surfaces at different depths: the sensor measures the amplitude-weighted mixture
// of their returns (2x2 sub-samples of the footprint, shifted by the lateral jitter).
void Renderer::FrameRender::mix_footprint(int u, int v, double jitter_u, double jitter_v, double filter_variate,
                                          Measurement& m) const {
  const std::size_t tile = tile_of(u, v);
  const std::uint16_t* ids = tile_ids_.data() + tile_begin_[tile];
  const std::size_t count = tile_begin_[tile + 1] - tile_begin_[tile];
  double sum_a = 0.0, sum_az = 0.0, z_lo = 1e300, z_hi = -1e300, best_a = -1.0;
  int hits = 0;
  for (int k = 0; k < 4; ++k) {
    const double su = u + jitter_u + ((k & 1) ? 0.25 : -0.25);
    const double sv = v + jitter_v + ((k & 2) ? 0.25 : -0.25);
    const Eigen::Vector3f r = renderer_.rays_.ray_bilinear(su, sv);
    CastHit sub;
    if (!cast_ray(prims_, ids, count, r.x(), r.y(), sub)) continue;
    const Prepared& p = prims_[static_cast<std::size_t>(sub.prim)];
    const Surface s = shade(p, sub, r.x(), r.y(), sensor_, focal_px_);
    ++hits;
    sum_a += s.amplitude;
    sum_az += s.amplitude * s.z;
    z_lo = std::min(z_lo, s.z);
    z_hi = std::max(z_hi, s.z);
    if (p.source->group == SurfaceGroup::kPerson) m.person = true;
    if (s.amplitude > best_a) {
      best_a = s.amplitude;
      m.cos_theta = s.cos_theta;
      m.normal = s.normal_camera;
    }
  }
  m.hit = hits > 0 && sum_a > 0.0;
  if (m.hit) {
    m.z = sum_az / sum_a;
    m.amplitude = sum_a / 4.0;
    m.mixed = z_hi - z_lo > sensor_.edge_depth_jump_m;
    m.removed = m.mixed && filter_variate < sensor_.edge_filter_removal;
  }
}

// Lateral noise moves depth edges (Fankhauser et al. measure it as the spread of an edge's position): at an edge
// pixel the depth is measured along the jittered ray. On smooth surfaces it adds nothing beyond the axial model,
// whose incidence term was measured on tilted planes and so already holds the effect of lateral spread there.
void Renderer::FrameRender::measure_jittered(int u, int v, double jitter_u, double jitter_v, Measurement& m) const {
  const std::size_t tile = tile_of(u, v);
  const Eigen::Vector3f r = renderer_.rays_.ray_bilinear(u + jitter_u, v + jitter_v);
  CastHit jittered;
  if (!cast_ray(prims_, tile_ids_.data() + tile_begin_[tile], tile_begin_[tile + 1] - tile_begin_[tile], r.x(), r.y(),
                jittered)) {
    m.hit = false;
    return;
  }
  const Prepared& q = prims_[static_cast<std::size_t>(jittered.prim)];
  const Surface s = shade(q, jittered, r.x(), r.y(), sensor_, focal_px_);
  m.z = s.z;
  m.cos_theta = s.cos_theta;
  m.normal = s.normal_camera;
  m.person = q.source->group == SurfaceGroup::kPerson;
}

// The range bias of light reaching the surface by way of another (multipath_bias), along the pixel-centre ray.
void Renderer::FrameRender::add_multipath(std::size_t i, Measurement& m) const {
  const Eigen::Vector3d ray(renderer_.rays_.x()[i], renderer_.rays_.y()[i], 1.0);
  const CentreSample& c = centre_[i];
  if (m.normal.isZero()) m.normal = Eigen::Vector3d(c.nx, c.ny, c.nz);
  if (m.normal.isZero()) return;
  const Eigen::Vector3d towards_camera = m.normal.dot(ray) > 0 ? Eigen::Vector3d(-m.normal) : m.normal;
  const Eigen::Vector3d point = m.z * ray;
  const double bias = multipath_bias(prims_, point, towards_camera, m.cos_theta, sensor_, focal_px_);
  m.z *= (point.norm() + bias) / point.norm();
}

// The pixel's outputs: masks and labels, the IR with its noise, and the depth with its noise where it is valid.
void Renderer::FrameRender::record(std::size_t i, const Measurement& m, double depth_variate, double ir_variate,
                                   RenderResult& result) const {
  const CentreSample& c = centre_[i];
  if (m.person) result.people_mask.pixels[i] = 255;
  if (options_.true_depth && c.prim >= 0) result.true_depth_m.pixels[i] = c.z;
  if (options_.labels && c.prim >= 0) {
    const PlacedPrimitive& source = *prims_[static_cast<std::size_t>(c.prim)].source;
    result.group.pixels[i] = static_cast<std::uint8_t>(source.group);
    result.object_id.pixels[i] = source.object_id;
  }
  if (options_.labels && m.mixed) result.mixed_mask.pixels[i] = 255;

  // IR: expected amplitude plus shot and read noise, clipped at saturation.
  double ir = m.hit ? m.amplitude : 0.0;
  if (sensor_.ir_noise) {
    ir += std::sqrt(sensor_.ir_shot_noise_gain * ir + sensor_.ir_read_noise * sensor_.ir_read_noise) * ir_variate;
  }
  result.frame.ir->pixels[i] = static_cast<std::uint16_t>(std::clamp(ir, 0.0, sensor_.ir_saturation) + 0.5);

  // Depth: valid only for a strong, unsaturated, in-range return that the edge filter kept.
  if (!m.hit || m.removed || m.amplitude < sensor_.min_amplitude || m.amplitude >= sensor_.ir_saturation) return;
  double measured = m.z;
  if (sensor_.axial_noise) {
    const double weak = m.amplitude < sensor_.noise_reference_amplitude
                            ? std::sqrt(sensor_.noise_reference_amplitude / m.amplitude)
                            : 1.0;
    const double theta = std::acos(std::clamp(m.cos_theta, 0.0, 1.0));
    measured += SensorModel::axial_sigma_m(m.z, theta) * sensor_.noise_scale * weak * depth_variate;
  }
  if (measured < sensor_.min_depth_m || measured > sensor_.max_depth_m) return;
  if (options_.float_depth) result.depth_m.pixels[i] = static_cast<float>(measured);
  result.frame.depth.pixels[i] = static_cast<std::uint16_t>(measured / sensor_.depth_step_m + 0.5);
}

RenderResult Renderer::render(const SceneSnapshot& scene, const Eigen::Isometry3d& T_room_camera,
                              const RenderOptions& options) const {
  if (scene.primitives.size() >= 65535) throw Error("render: at most 65534 primitives per scene", ErrorKind::kUsage);
  FrameRender frame(*this, options);
  frame.prepare_primitives(scene, T_room_camera);
  frame.cull_tiles();
  frame.cast_centre_rays();
  return frame.measure_pixels();
}

}  // namespace recal::sim
