#pragma once
// The Kinect v2 time-of-flight sensor model of the simulator: what turns exact ray-cast distances into the depth and
// IR images the real device delivers. Equations and sources are in docs/SIMULATOR.md.
//
// Depth is z along the optical axis (the Kinect convention: p_camera = depth * ray(u, v)), quantised to
// depth_step_m. Noise is drawn per pixel from counter-based streams, so images depend on the seed and the frame key,
// never on the thread count.

#include <cstdint>
#include <string>

namespace recal::sim {

struct SensorModel {
  // --- range ---
  double min_depth_m = 0.5;  ///< closer returns are invalid (Kinect v2 minimum range)
  double max_depth_m = 4.5;  ///< farther returns are invalid

  // --- depth noise ---
  /// Axial noise on (Fankhauser et al. 2015, the Kinect v2 axial model): sigma_z [mm] = 1.5 - 0.5 z + 0.3 z^2
  /// + 0.1 z^1.5 theta^2 / (pi/2 - theta)^2, z [m], theta the incidence angle.
  bool axial_noise = true;
  double noise_scale = 1.0;  ///< multiplies sigma_z ("extra noise" scenarios use > 1)
  /// Lateral noise [px]: at depth edges the pixel's ray is jittered by a Gaussian of this standard deviation
  /// (clamped to 3 sigma), which moves the edges (on smooth surfaces the axial model already holds its effect).
  double lateral_noise_px = 0.5;
  /// Below this expected IR amplitude [DN] the return is weak and sigma_z grows as sqrt(reference / amplitude)
  /// (shot-noise-limited phase estimation); at or above it the Fankhauser model holds unchanged.
  double noise_reference_amplitude = 150.0;
  double depth_step_m = 0.001;  ///< quantisation step of the raw depth (1 mm, the Kinect v2 output unit)
  std::uint16_t invalid_depth = 0;  ///< raw value of an invalid pixel

  // --- IR image: amplitude = ir_gain * albedo * cos(theta) / r^2 * cos(alpha)^falloff_exponent ---
  double ir_gain = 10000.0;          ///< [DN m^2]: amplitude of albedo 1 at 1 m, normal incidence, on axis
  double ir_falloff_exponent = 2.0;  ///< illumination and lens fall-off with the angle alpha from the optical axis
  bool ir_noise = true;
  double ir_shot_noise_gain = 2.0;   ///< shot noise variance = gain * amplitude [DN^2]
  double ir_read_noise = 3.0;        ///< additive read noise sigma [DN]
  double ir_saturation = 65535.0;    ///< amplitude clipped here; saturated pixels have no valid depth
  /// Expected amplitude [DN] below which the sensor reports no depth (dark or grazing surfaces, far floor).
  double min_amplitude = 40.0;

  // --- mixed ("flying") pixels at depth discontinuities ---
  bool flying_pixels = true;
  double edge_depth_jump_m = 0.02;  ///< neighbours differing by more than this make a pixel an edge pixel
  /// Fraction of mixed pixels that the sensor's edge filter removes (libfreenect2/Kinect SDK style edge-aware
  /// filtering invalidates most, not all, of them).
  double edge_filter_removal = 0.7;

  // --- multipath (optional) ---
  bool multipath = false;             ///< single-bounce bias in concave corners
  double multipath_strength = 1.0;    ///< scales the Lambertian indirect/direct ratio (1 = physical estimate)
  double multipath_length_m = 0.15;   ///< the indirect contribution decays as exp(-s / length) with distance s

  /// Axial standard deviation [m] at depth z [m] and incidence angle theta [rad] (before noise_scale and the
  /// amplitude term). theta is clamped below pi/2 - 0.01.
  static double axial_sigma_m(double z_m, double theta_rad);

  /// No noise of any kind, no mixed pixels, no multipath: depth is the exact ray-cast z (float output) and IR the
  /// exact amplitude. Range and amplitude validity still apply.
  static SensorModel ideal();

  /// Throws recal::Error naming `context` for values that cannot work (negative sigma, min > max range, ...).
  void validate(const std::string& context) const;
};

}  // namespace recal::sim
