#include "recal/sim/texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "recal/core/error.hpp"
#include "recal/sim/random.hpp"

namespace recal::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double mix(double a, double b, double k) { return a + (b - a) * k; }
// floor() without the library call (x86-64 without SSE4.1 has no inline rounding instruction); |x| < 2^62.
long floor_to_long(double x) {
  const long i = static_cast<long>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}
// One mixing round over a linear combination of the keys: plenty for texture layouts and 4x cheaper than
// chaining hash_keys, which matters because textures are evaluated for every pixel.
std::uint64_t cell_hash(std::uint32_t seed, long i, long j, std::uint64_t salt) {
  return mix64(static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL ^
               static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL ^ (static_cast<std::uint64_t>(seed) << 20) ^
               salt * 0x165667b19e3779f9ULL);
}
double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// Box-filtered coverage of a binary pattern on a square grid of `cell` [m]: the fraction of the footprint square
// (side w, centred at x, y) covered by cells where on(i, j). Exact for a box filter; beyond a few cells per
// footprint the pattern is below the pixel's resolution and its mean fill is returned.
template <typename On>
double grid_coverage(double x, double y, double cell, double w, double mean_fill, const On& on) {
  if (w <= 1e-9) return on(floor_to_long(x / cell), floor_to_long(y / cell)) ? 1.0 : 0.0;
  if (w >= 4.0 * cell) return mean_fill;
  const double x0 = x - 0.5 * w, x1 = x + 0.5 * w, y0 = y - 0.5 * w, y1 = y + 0.5 * w;
  const long i0 = floor_to_long(x0 / cell), i1 = floor_to_long(x1 / cell);
  const long j0 = floor_to_long(y0 / cell), j1 = floor_to_long(y1 / cell);
  double sum = 0.0;
  for (long j = j0; j <= j1; ++j) {
    const double oy = overlap(y0, y1, j * cell, (j + 1) * cell);
    for (long i = i0; i <= i1; ++i) {
      if (on(i, j)) sum += oy * overlap(x0, x1, i * cell, (i + 1) * cell);
    }
  }
  const double exact = sum / (w * w);
  // Fade towards the mean between 2 and 4 cells per footprint so that zooming out has no visible step.
  const double k = clamp01((w / cell - 2.0) / 2.0);
  return mix(exact, mean_fill, k);
}

// Integral of a square wave that is 1 on [k p, k p + duty p): exact box filtering of stripes.
double square_wave_integral(double x, double period, double duty) {
  const double k = std::floor(x / period);
  return k * duty * period + std::min(x - k * period, duty * period);
}
double stripe_coverage(double x, double period, double duty, double w) {
  if (w <= 1e-9) return (x - std::floor(x / period) * period) < duty * period ? 1.0 : 0.0;
  return (square_wave_integral(x + 0.5 * w, period, duty) - square_wave_integral(x - 0.5 * w, period, duty)) / w;
}

// Smooth value noise in [0, 1] on a unit lattice. Lattice values come from a 256 x 256 table of hashed values
// (built once), shifted per seed and octave, so one evaluation costs four loads instead of four hashes; the
// period of 256 cells is 20 m for a 8 cm floor pattern and never shows within one surface.
constexpr int kNoiseSize = 256;
const std::vector<float>& noise_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kNoiseSize * kNoiseSize);
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<float>(to_unit(mix64(0x5eed0000ULL + k)));
    return t;
  }();
  return table;
}

double value_noise(double x, double y, std::uint32_t seed, std::uint64_t octave) {
  const long i = floor_to_long(x), j = floor_to_long(y);
  const double fx = x - i, fy = y - j;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const std::uint64_t shift = mix64((static_cast<std::uint64_t>(seed) << 8) ^ octave);
  const long i0 = (i + static_cast<long>(shift & 0xff)) & (kNoiseSize - 1);
  const long j0 = (j + static_cast<long>((shift >> 8) & 0xff)) & (kNoiseSize - 1);
  const long i1 = (i0 + 1) & (kNoiseSize - 1), j1 = (j0 + 1) & (kNoiseSize - 1);
  const float* t = noise_table().data();
  auto v = [&](long a, long b) { return static_cast<double>(t[b * kNoiseSize + a]); };
  return mix(mix(v(i0, j0), v(i1, j0), sx), mix(v(i0, j1), v(i1, j1), sx), sy);
}

// 3x5 glyphs (bit 14 = top-left, row-major): digits and a few capitals, enough to look like print.
constexpr std::array<std::uint16_t, 20> kGlyphs = {
    0x7B6F, 0x2C97, 0x73E7, 0x73CF, 0x5BC9, 0x79CF, 0x79EF, 0x7249, 0x7BEF, 0x7BCF,  // 0-9
    0x2BED, 0x79E7, 0x79E4, 0x5BED, 0x4927, 0x7BE4, 0x7492, 0x5B6F, 0x6BAD, 0x5AAD,  // A E F H L P T U R K-ish
};

// Text lines of glyphs on a module grid of `module` [m]: glyph 3x5 modules, advance 4, line pitch 7.
bool text_on(long i, long j, std::uint32_t seed, double density) {
  const long glyph_col = i >= 0 ? i / 4 : -((-i + 3) / 4);
  const long sub_col = i - 4 * glyph_col;
  const long line = j >= 0 ? j / 7 : -((-j + 6) / 7);
  const long sub_row = j - 7 * line;
  if (sub_col == 3 || sub_row >= 5) return false;
  const std::uint64_t line_hash = cell_hash(seed, 0, line, 0x7e47ULL);
  if (to_unit(line_hash) >= density) return false;  // empty line (paragraph gap)
  // Lines are runs of 8-40 glyphs separated by gaps, like columns of print.
  const long run = 8 + static_cast<long>((line_hash >> 8) % 33);
  const long gap = 3 + static_cast<long>((line_hash >> 20) % 6);
  const long offset = static_cast<long>((line_hash >> 32) % 50);
  long position = (glyph_col + offset) % (run + gap);
  if (position < 0) position += run + gap;
  if (position >= run) return false;
  const std::uint64_t glyph_hash = cell_hash(seed, glyph_col, line, 0x91f0ULL);
  if ((glyph_hash & 0xff) < 40) return false;  // word space
  const std::uint16_t glyph = kGlyphs[(glyph_hash >> 8) % kGlyphs.size()];
  const int bit = 14 - static_cast<int>((4 - sub_row) * 3 + sub_col);
  return ((glyph >> bit) & 1) != 0;
}

// 2D-code-like markers: 9x9 modules (finder ring + random interior) with a 2-module quiet zone.
bool code_on(long i, long j, std::uint32_t seed) {
  constexpr long kPitch = 11;
  const long mi = i >= 0 ? i / kPitch : -((-i + kPitch - 1) / kPitch);
  const long mj = j >= 0 ? j / kPitch : -((-j + kPitch - 1) / kPitch);
  const long a = i - kPitch * mi, b = j - kPitch * mj;
  if (a >= 9 || b >= 9) return false;
  if (a == 0 || b == 0 || a == 8 || b == 8) return true;
  if (a == 1 || b == 1 || a == 7 || b == 7) return false;
  return (cell_hash(seed, i, j, 0xc0deULL) & 1) != 0;
}

// 1D barcodes: blocks of 48 x 30 modules holding 40 x 22 modules of random bars.
bool barcode_on(long i, long j, std::uint32_t seed) {
  constexpr long kWidth = 48, kHeight = 30;
  const long bi = i >= 0 ? i / kWidth : -((-i + kWidth - 1) / kWidth);
  const long bj = j >= 0 ? j / kHeight : -((-j + kHeight - 1) / kHeight);
  const long a = i - kWidth * bi, b = j - kHeight * bj;
  if (a < 4 || a >= 44 || b < 4 || b >= 26) return false;
  if (a == 4 || a == 43) return true;  // guard bars
  return (cell_hash(seed, i, bj, 0xba5ULL) & 3) < 2;
}

double speckle(const Material& m, double s, double t, double w) {
  // Octaves from scale_m down to the footprint: features smaller than two footprints average out.
  double sum = 0.0, weight = 0.0, size = m.scale_m, amplitude = 1.0;
  for (int octave = 0; octave < 5; ++octave) {
    const double visibility = clamp01((size / std::max(w, 1e-9) - 1.0) / 2.0);
    const double noise = visibility > 0.0 ? value_noise(s / size, t / size, m.seed, octave) : 0.5;
    sum += amplitude * (visibility * noise + (1 - visibility) * 0.5);
    weight += amplitude;
    size *= 0.5;
    amplitude *= 0.6;
  }
  return sum / weight;
}

double wood(const Material& m, double s, double t, double w) {
  const double p = m.scale_m;
  // Grain runs along s; bands are warped by low-frequency noise like growth rings cut at an angle.
  const double warp = 0.8 * p * (value_noise(s / (9 * p), t / (4 * p), m.seed, 11) - 0.5) +
                      2.0 * p * (value_noise(s / (40 * p), t / (15 * p), m.seed, 12) - 0.5);
  const double phase = (t + warp) / p;
  const double band_visibility = std::exp(-2.0 * (w / p) * (w / p));
  const double wave = 0.5 + 0.5 * std::sin(kTwoPi * phase);
  const double band = wave * wave * wave;
  const double fibre_size = 0.25 * p;
  const double fibre_visibility = clamp01((fibre_size / std::max(w, 1e-9) - 1.0) / 2.0);
  const double fibre = fibre_visibility > 0.0 ? value_noise(s / (6 * fibre_size), t / fibre_size, m.seed, 13) : 0.5;
  const double k = 0.55 * (band_visibility * band + (1 - band_visibility) * 0.3125) +
                   0.45 * (fibre_visibility * fibre + (1 - fibre_visibility) * 0.5);
  return mix(m.albedo, m.ink, k);
}

double text_coverage(double s, double t, double module, double w, std::uint32_t seed, double density) {
  return grid_coverage(s, t, module, w, 0.3 * density,
                       [&](long i, long j) { return text_on(i, j, seed, density); });
}

double labels(const Material& m, double s, double t, double w) {
  // Label cells of 16 x 10 glyph heights; each holds at most one label of random size and content.
  const double h = m.scale_m;
  const double cell_x = 16 * h, cell_y = 10 * h;
  const long ci = floor_to_long(s / cell_x), cj = floor_to_long(t / cell_y);
  const double half = 0.5 * w;
  double albedo = 0.0, covered = 0.0;
  // The footprint can touch the neighbouring cells' labels when it is near a cell border.
  for (long dj = -1; dj <= 1; ++dj) {
    for (long di = -1; di <= 1; ++di) {
      const long i = ci + di, j = cj + dj;
      RandomStream r(cell_hash(m.seed, i, j, 0x1abe1ULL));
      if (r.uniform() >= m.density) continue;
      const double wx = cell_x * r.uniform(0.5, 0.9), wy = cell_y * r.uniform(0.45, 0.85);
      const double x0 = i * cell_x + r.uniform(0.03, 0.97 - wx / cell_x) * cell_x;
      const double y0 = j * cell_y + r.uniform(0.03, 0.97 - wy / cell_y) * cell_y;
      const double area = overlap(s - half, s + half, x0, x0 + wx) * overlap(t - half, t + half, y0, y0 + wy);
      const double cover = w <= 1e-9 ? ((s >= x0 && s < x0 + wx && t >= y0 && t < y0 + wy) ? 1.0 : 0.0)
                                     : area / (w * w);
      if (cover <= 0.0) continue;
      // Content in label coordinates, with a margin of half a glyph.
      const double u = s - x0 - 0.5 * h, v = t - y0 - 0.5 * h;
      const double content_w = wx - h, content_h = wy - h;
      const std::uint32_t content_seed = static_cast<std::uint32_t>(r.next_u64());
      const double kind = r.uniform();
      double ink = 0.0;
      if (u >= -half && v >= -half && u <= content_w + half && v <= content_h + half) {
        auto inside = [&](long a, long b, double module) {
          return a >= 0 && b >= 0 && (a + 1) * module <= content_w && (b + 1) * module <= content_h;
        };
        if (kind < 0.55) {
          const double module = h / 5.0;
          ink = grid_coverage(u, v, module, w, 0.25, [&](long a, long b) {
            return inside(a, b, module) && text_on(a, b, content_seed, 0.8);
          });
        } else if (kind < 0.8) {
          const double module = std::min(content_w, content_h) / 11.0;
          ink = grid_coverage(u, v, module, w, 0.45, [&](long a, long b) {
            return inside(a, b, module) && code_on(a + 1, b + 1, content_seed);
          });
        } else {
          const double module = content_w / 48.0;
          ink = grid_coverage(u, v, module, w, 0.35, [&](long a, long b) {
            return inside(a, b, module) && barcode_on(a, static_cast<long>(b * module / (content_h / 30.0)),
                                                      content_seed);
          });
        }
      }
      albedo += cover * mix(m.paper, m.ink, ink);
      covered += cover;
    }
  }
  covered = std::min(covered, 1.0);
  return albedo + (1.0 - covered) * m.albedo;
}

}  // namespace

const char* pattern_name(Pattern pattern) {
  switch (pattern) {
    case Pattern::kPlain: return "plain";
    case Pattern::kStripes: return "stripes";
    case Pattern::kChecker: return "checker";
    case Pattern::kDots: return "dots";
    case Pattern::kWood: return "wood";
    case Pattern::kSpeckle: return "speckle";
    case Pattern::kText: return "text";
    case Pattern::kLabels: return "labels";
    case Pattern::kCode: return "code";
    case Pattern::kBarcode: return "barcode";
  }
  return "plain";
}

std::vector<std::string> pattern_names() {
  return {"plain", "stripes", "checker", "dots", "wood", "speckle", "text", "labels", "code", "barcode"};
}

bool pattern_from_name(const std::string& name, Pattern& out) {
  for (int i = 0; i <= static_cast<int>(Pattern::kBarcode); ++i) {
    if (name == pattern_name(static_cast<Pattern>(i))) {
      out = static_cast<Pattern>(i);
      return true;
    }
  }
  return false;
}

void Material::validate(const std::string& context) const {
  auto check = [&](double value, double lo, double hi, const char* field) {
    if (!std::isfinite(value) || value < lo || value > hi) {
      throw Error(context, std::string(field) + " must be a number in [" + std::to_string(lo) + ", " +
                               std::to_string(hi) + "]");
    }
  };
  check(albedo, 0.0, 2.0, "albedo");
  check(ink, 0.0, 2.0, "ink");
  check(paper, 0.0, 2.0, "paper");
  check(density, 0.0, 1.0, "density");
  if (!std::isfinite(scale_m) || scale_m < 1e-4 || scale_m > 10.0) {
    throw Error(context, "scale must be a number in [0.0001, 10] (metres)");
  }
  if (!std::isfinite(angle_rad)) throw Error(context, "angle_deg must be finite");
}

TextureSampler::TextureSampler(const Material& material)
    : material_(material),
      cos_(std::cos(material.angle_rad)),
      sin_(std::sin(material.angle_rad)),
      // Offset by the seed so that equal materials on different surfaces do not line up.
      offset_s_(37.0 * material.scale_m * to_unit(hash_keys(material.seed, 1))),
      offset_t_(37.0 * material.scale_m * to_unit(hash_keys(material.seed, 2))) {}

double albedo_at(const Material& m, double s, double t, double footprint_m) {
  return TextureSampler(m).albedo(s, t, footprint_m);
}

double TextureSampler::albedo(double s_in, double t_in, double footprint_m) const {
  const Material& m = material_;
  if (m.pattern == Pattern::kPlain) return m.albedo;
  const double s = cos_ * s_in + sin_ * t_in + offset_s_;
  const double t = -sin_ * s_in + cos_ * t_in + offset_t_;
  const double w = std::max(footprint_m, 0.0);
  switch (m.pattern) {
    case Pattern::kPlain: return m.albedo;
    case Pattern::kStripes: return mix(m.albedo, m.ink, stripe_coverage(s, m.scale_m, 0.5, w));
    case Pattern::kChecker: {
      const double a = stripe_coverage(s, 2 * m.scale_m, 0.5, w), b = stripe_coverage(t, 2 * m.scale_m, 0.5, w);
      return mix(m.albedo, m.ink, a + b - 2 * a * b);
    }
    case Pattern::kDots: {
      const double spacing = m.scale_m, radius = 0.3 * spacing;
      const double mean = m.density * kTwoPi * 0.5 * radius * radius / (spacing * spacing);
      if (w >= spacing) return mix(m.albedo, m.ink, mean);
      const long i = floor_to_long(s / spacing), j = floor_to_long(t / spacing);
      if (to_unit(cell_hash(m.seed, i, j, 0xd075ULL)) >= m.density) return m.albedo;
      const double dx = s - (i + 0.5) * spacing, dy = t - (j + 0.5) * spacing;
      const double signed_distance = std::sqrt(dx * dx + dy * dy) - radius;
      const double cover = w <= 1e-9 ? (signed_distance < 0 ? 1.0 : 0.0) : clamp01(0.5 - signed_distance / w);
      return mix(m.albedo, m.ink, mix(cover, mean, clamp01(w / spacing)));
    }
    case Pattern::kWood: return wood(m, s, t, w);
    case Pattern::kSpeckle: return mix(m.albedo, m.ink, speckle(m, s, t, w));
    case Pattern::kText: return mix(m.albedo, m.ink, text_coverage(s, t, m.scale_m / 5.0, w, m.seed, m.density));
    case Pattern::kLabels: return labels(m, s, t, w);
    case Pattern::kCode:
      return mix(m.albedo, m.ink,
                 grid_coverage(s, t, m.scale_m, w, 0.45, [&](long i, long j) { return code_on(i, j, m.seed); }));
    case Pattern::kBarcode:
      return mix(m.albedo, m.ink,
                 grid_coverage(s, t, m.scale_m, w, 0.3, [&](long i, long j) { return barcode_on(i, j, m.seed); }));
  }
  return m.albedo;
}

namespace {

struct Preset {
  const char* name;
  Material material;
};

Material make(Pattern pattern, double albedo, double ink, double scale_m, double density = 1.0,
              double paper = 0.85, double angle_rad = 0.0) {
  Material m;
  m.pattern = pattern;
  m.albedo = albedo;
  m.ink = ink;
  m.scale_m = scale_m;
  m.density = density;
  m.paper = paper;
  m.angle_rad = angle_rad;
  return m;
}

const std::vector<Preset>& presets() {
  static const std::vector<Preset> kPresets = {
      {"wood", make(Pattern::kWood, 0.55, 0.36, 0.03)},
      {"wood-dark", make(Pattern::kWood, 0.32, 0.2, 0.025)},
      {"laminate", make(Pattern::kSpeckle, 0.62, 0.55, 0.02)},
      {"cardboard", make(Pattern::kLabels, 0.42, 0.05, 0.012, 0.55, 0.88)},
      {"cardboard-plain", make(Pattern::kSpeckle, 0.42, 0.34, 0.01)},
      {"plastic-bright", make(Pattern::kPlain, 0.75, 0.75, 0.02)},
      {"plastic-grey", make(Pattern::kPlain, 0.4, 0.4, 0.02)},
      {"plastic-dark", make(Pattern::kPlain, 0.07, 0.07, 0.02)},
      {"bin", make(Pattern::kLabels, 0.3, 0.05, 0.01, 0.35, 0.9)},
      {"metal", make(Pattern::kSpeckle, 0.6, 0.45, 0.004)},
      {"rubber-black", make(Pattern::kPlain, 0.025, 0.025, 0.02)},
      {"pegboard", make(Pattern::kDots, 0.62, 0.03, 0.025)},
      {"concrete", make(Pattern::kSpeckle, 0.32, 0.2, 0.08)},
      {"floor-tiles", make(Pattern::kChecker, 0.36, 0.26, 0.3)},
      {"wall", make(Pattern::kSpeckle, 0.7, 0.62, 0.15)},
      {"poster", make(Pattern::kText, 0.82, 0.08, 0.03, 0.7)},
      {"printed", make(Pattern::kText, 0.85, 0.06, 0.012, 0.8)},
      {"code", make(Pattern::kCode, 0.85, 0.05, 0.008)},
      {"barcode", make(Pattern::kBarcode, 0.85, 0.05, 0.0015)},
      {"hazard-stripes", make(Pattern::kStripes, 0.7, 0.08, 0.05, 1.0, 0.85, 0.7853981633974483)},
      {"checker", make(Pattern::kChecker, 0.8, 0.08, 0.03)},
      {"cutting-mat", make(Pattern::kChecker, 0.22, 0.16, 0.01)},
      {"foam", make(Pattern::kSpeckle, 0.12, 0.05, 0.006)},
      {"fabric", make(Pattern::kSpeckle, 0.45, 0.3, 0.02)},
      {"fabric-dark", make(Pattern::kSpeckle, 0.15, 0.08, 0.02)},
      {"skin", make(Pattern::kPlain, 0.55, 0.55, 0.02)},
      {"hair", make(Pattern::kPlain, 0.12, 0.12, 0.02)},
      {"retro-tape", make(Pattern::kStripes, 1.9, 0.8, 0.02)},
  };
  return kPresets;
}

}  // namespace

bool material_preset(const std::string& name, Material& out) {
  for (const Preset& p : presets()) {
    if (name == p.name) {
      out = p.material;
      return true;
    }
  }
  return false;
}

std::vector<std::string> material_preset_names() {
  std::vector<std::string> names;
  for (const Preset& p : presets()) names.emplace_back(p.name);
  return names;
}

}  // namespace recal::sim
