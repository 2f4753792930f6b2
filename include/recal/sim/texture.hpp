#pragma once
// Procedural IR albedo textures for simulated surfaces.
//
// A Material says how much of the sensor's active 850 nm illumination a surface reflects (albedo, Lambertian) and
// how that varies across the surface: printed labels with text-like glyphs, 2D codes, barcodes, wood grain, dots,
// stripes, checkers, speckle, plain. Patterns are evaluated at surface coordinates (s, t) in metres and filtered
// over the pixel's footprint on the surface (analytic box-filter coverage of the pattern's cells), so an image shows
// band-limited texture instead of aliasing noise, and the same surface seen from a slightly different pose gives
// the same keypoints, as a real camera does.
//
// Thread-safety: pure functions of their arguments.

#include <cstdint>
#include <string>
#include <vector>

namespace recal::sim {

enum class Pattern {
  kPlain,    ///< constant albedo
  kStripes,  ///< parallel bands of period scale_m, ink on base
  kChecker,  ///< squares of side scale_m
  kDots,     ///< disks on a grid of spacing scale_m (pegboard holes, dotted prints); `density` of cells filled
  kWood,     ///< grain bands of period scale_m, warped, with fibre lines
  kSpeckle,  ///< multi-octave value noise down to scale_m (concrete floor, foam, fabric)
  kText,     ///< lines of glyphs of height scale_m (printed text), ink on base
  kLabels,   ///< base surface with paper labels carrying text, codes and bars, glyph height scale_m
  kCode,     ///< 2D-code-like markers of module size scale_m
  kBarcode,  ///< 1D barcodes of module width scale_m
};

/// The name used in scene JSON ("plain", "stripes", ...), and its inverse (false for an unknown name).
const char* pattern_name(Pattern pattern);
bool pattern_from_name(const std::string& name, Pattern& out);
/// Every pattern name, for messages.
std::vector<std::string> pattern_names();

struct Material {
  Pattern pattern = Pattern::kPlain;
  double albedo = 0.5;    ///< base IR reflectance; 0..1 diffuse, up to 2 for retro-reflective tape
  double ink = 0.08;      ///< reflectance of print, grain, holes (the pattern's second tone)
  double paper = 0.85;    ///< reflectance of the labels of kLabels
  double scale_m = 0.02;  ///< characteristic size [m]: period, spacing, glyph height, module size
  double density = 1.0;   ///< fraction of cells used (dots, labels, glyph strokes), 0..1
  double angle_rad = 0.0; ///< rotation of the pattern on the surface
  std::uint32_t seed = 0; ///< varies the pattern's layout; two surfaces with different seeds differ

  /// Throws recal::Error naming `context` unless every value is finite and in range.
  void validate(const std::string& context) const;
};

/// IR albedo of `material` at surface coordinates (s, t) [m], averaged over a square footprint of side
/// `footprint_m` (the pixel's size on the surface). Result >= 0.
double albedo_at(const Material& material, double s, double t, double footprint_m);

/// albedo_at() with the per-material set-up (pattern rotation and offset) done once, for evaluating one surface at
/// many points.
class TextureSampler {
 public:
  explicit TextureSampler(const Material& material);
  double albedo(double s, double t, double footprint_m) const;
  const Material& material() const { return material_; }

 private:
  Material material_;
  double cos_, sin_, offset_s_, offset_t_;
};

/// Named materials for scene JSON ("wood", "cardboard", "plastic-dark", ...); false for an unknown name.
bool material_preset(const std::string& name, Material& out);
std::vector<std::string> material_preset_names();

}  // namespace recal::sim
